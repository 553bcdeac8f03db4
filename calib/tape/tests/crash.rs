//! A tape cut at any byte reads back every message of every complete chunk; a damaged tape gives
//! an error naming the offset and the record, never a panic.

mod common;
use calib_tape::{Tape, TapeOptions};
use rand::{Rng, SeedableRng};
use std::collections::BTreeSet;
use std::path::Path;

/// For each chunk of the complete tape (read with the mcap crate directly): where its record
/// ends and the (log time, channel, bytes) of its messages.
/// A message as compared: log time, topic, bytes.
type Msg = (u64, String, Vec<u8>);

fn chunks_of(bytes: &[u8]) -> Vec<(u64, Vec<Msg>)> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .map(|idx| {
            let msgs = summary
                .stream_chunk(bytes, idx)
                .unwrap()
                .map(|m| {
                    let m = m.unwrap();
                    (m.log_time, m.channel.topic.clone(), m.data.into_owned())
                })
                .collect();
            (idx.chunk_start_offset + idx.chunk_length, msgs)
        })
        .collect()
}

fn read_all(name: &Path, bytes: Vec<u8>) -> Result<BTreeSet<Msg>, String> {
    let tape = Tape::from_bytes(name, bytes).map_err(|e| e.to_string())?;
    tape.messages(&[])
        .map_err(|e| e.to_string())?
        .map(|m| {
            m.map(|m| (m.log_time, m.topic, m.data))
                .map_err(|e| e.to_string())
        })
        .collect()
}

/// A test drive of `seconds` written with `chunk_size` chunks; its path and bytes.
fn drive(test: &str, seconds: f64, chunk_size: u64) -> (std::path::PathBuf, Vec<u8>) {
    let path = calib_testdata::scratch(test).join("drive.mcap");
    common::write_drive(
        &path,
        seconds,
        TapeOptions {
            chunk_size,
            ..TapeOptions::default()
        },
    );
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

#[test]
fn a_tape_cut_anywhere_keeps_every_complete_chunk() {
    let (_, full) = drive("cut_tape", 3.0, 64 << 10);
    let chunks = chunks_of(&full);
    assert!(chunks.len() > 20, "want many chunks, got {}", chunks.len());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut cuts: Vec<usize> = (0..400).map(|_| rng.gen_range(8..full.len())).collect();
    // Every chunk boundary and its neighbours, and the very ends.
    for (end, _) in &chunks {
        let e = *end as usize;
        cuts.extend([e - 1, e, e + 1]);
    }
    cuts.extend([8, 9, 20, full.len() - 1]);
    for cut in cuts {
        let expected: BTreeSet<_> = chunks
            .iter()
            .filter(|(end, _)| *end as usize <= cut)
            .flat_map(|(_, m)| m.iter().cloned())
            .collect();
        let got = read_all(Path::new("cut.mcap"), full[..cut].to_vec())
            .unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert_eq!(got.len(), expected.len(), "cut at {cut}");
        assert_eq!(got, expected, "cut at {cut}");
    }
}

#[test]
fn cut_tape_reports_where_it_ends_and_keeps_its_metadata() {
    let (_, full) = drive("cut_tape_meta", 1.0, 32 << 10);
    let tape = Tape::from_bytes(Path::new("cut.mcap"), full[..full.len() / 2].to_vec()).unwrap();
    let (offset, why) = tape.truncated().unwrap();
    assert!(*offset as usize <= full.len() / 2, "{offset}");
    assert!(why.contains("cut"), "{why}");
    assert!(tape.metadata(calib_tape::TAPE_METADATA).is_some());
    assert!(tape
        .topics()
        .iter()
        .any(|t| t.topic == "/scan" && t.count > 0));
    // Reading one topic of a recovered tape through the rebuilt index yields only that topic.
    let odom = tape.read::<calib_tape::msg::Odometry>("/odom").unwrap();
    let counted = tape
        .topics()
        .into_iter()
        .find(|t| t.topic == "/odom")
        .unwrap()
        .count;
    assert!(!odom.is_empty());
    assert_eq!(odom.len() as u64, counted);
}

#[test]
fn damaged_tapes_give_errors_with_offsets_never_panics() {
    let (_, full) = drive("damaged_tape", 1.0, 32 << 10);
    // Not an MCAP file at all.
    let e = Tape::from_bytes(Path::new("x.mcap"), b"hello world, not a tape".to_vec())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("x.mcap: corrupt magic record at byte 0"), "{e}");
    // A damaged chunk length in a tape without summary: named by offset.
    let chunks = chunks_of(&full);
    let summary = mcap::Summary::read(&full).unwrap().unwrap();
    let second_chunk = summary.chunk_indexes[1].chunk_start_offset as usize;
    let mut bad = full[..chunks[3].0 as usize].to_vec();
    // The chunk's compression string length (after three u64 and a u32): now absurd.
    bad[second_chunk + 9 + 28..second_chunk + 9 + 32].copy_from_slice(&[0xff; 4]);
    let e = read_all(Path::new("bad.mcap"), bad).err().unwrap();
    assert!(e.contains(&format!("at byte {second_chunk}")), "{e}");
    // Random damage anywhere: an error or fewer messages, never a panic.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for round in 0..1000 {
        let mut b = full.clone();
        for _ in 0..rng.gen_range(1..8) {
            let i = rng.gen_range(0..b.len());
            b[i] = rng.gen();
        }
        if round % 3 == 0 {
            b.truncate(rng.gen_range(0..b.len()));
        }
        let r = std::panic::catch_unwind(|| {
            if let Ok(tape) = Tape::from_bytes(Path::new("fuzz.mcap"), b) {
                let _ = tape.topics();
                if let Ok(it) = tape.messages(&[]) {
                    for m in it.flatten() {
                        let _ = m.decode::<calib_tape::msg::LaserScan>();
                        let _ = m.decode::<calib_tape::msg::Image>();
                    }
                }
            }
        });
        assert!(r.is_ok(), "panic on damaged tape, round {round}");
    }
}

#[test]
fn a_slow_tape_cut_anywhere_loses_at_most_the_last_second() {
    // Laser and odometry only: far below the chunk size, so chunks close by time.
    let dir = calib_testdata::scratch("cut_slow_tape");
    let path = dir.join("slow.mcap");
    let mut w = calib_tape::TapeWriter::create(&path, TapeOptions::default()).unwrap();
    for k in 0..1000u64 {
        let t = k as f64 * 0.01;
        w.write("/odom", k * 10_000_000, &common::odom(t)).unwrap();
        if k % 4 == 0 {
            w.write("/scan", k * 10_000_000, &common::scan(t, k as usize))
                .unwrap();
        }
    }
    w.finish().unwrap();
    let full = std::fs::read(&path).unwrap();
    assert!(chunks_of(&full).len() >= 9, "one chunk a second");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..100 {
        let cut = rng.gen_range(8..full.len());
        let got = read_all(Path::new("slow.mcap"), full[..cut].to_vec()).unwrap();
        // Everything logged more than a second before the last message kept was kept too.
        let last = got.iter().map(|m| m.0).max().unwrap_or(0);
        let fraction = cut as f64 / full.len() as f64;
        let expected_at_least = (fraction * 10.0 - 2.0).max(0.0);
        assert!(
            last as f64 * 1e-9 >= expected_at_least,
            "cut at {cut}: last kept {last}"
        );
        let odom_kept = got.iter().filter(|m| m.1 == "/odom").count() as u64;
        assert_eq!(
            odom_kept,
            if got.is_empty() {
                0
            } else {
                last / 10_000_000 + 1
            },
            "no gaps in what is kept"
        );
    }
}
