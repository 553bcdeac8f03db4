//! A tape cut at any byte reads back every message of every complete chunk; a damaged tape gives
//! an error naming the offset and the record, never a panic.

mod common;
use calib_tape::{Tape, TapeOptions};
use rand::{Rng, SeedableRng};
use std::collections::BTreeSet;
use std::path::Path;

/// For each chunk of the complete tape (read with the mcap crate directly): where its record
/// ends and the (log time, channel, bytes) of its messages.
fn chunks_of(bytes: &[u8]) -> Vec<(u64, Vec<(u64, String, Vec<u8>)>)> {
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

fn read_all(name: &Path, bytes: Vec<u8>) -> Result<BTreeSet<(u64, String, Vec<u8>)>, String> {
    let tape = Tape::from_bytes(name, bytes).map_err(|e| e.to_string())?;
    tape.messages(&[]).map_err(|e| e.to_string())?.map(|m| m.map(|m| (m.log_time, m.topic, m.data)).map_err(|e| e.to_string())).collect()
}

#[test]
fn a_tape_cut_anywhere_keeps_every_complete_chunk() {
    let dir = calib_testdata::scratch("cut_tape");
    let path = dir.join("drive.mcap");
    common::write_drive(&path, 3.0, TapeOptions { chunk_size: 64 << 10, ..TapeOptions::default() });
    let full = std::fs::read(&path).unwrap();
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
        let expected: BTreeSet<_> =
            chunks.iter().filter(|(end, _)| *end as usize <= cut).flat_map(|(_, m)| m.iter().cloned()).collect();
        let got = read_all(Path::new("cut.mcap"), full[..cut].to_vec())
            .unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert_eq!(got.len(), expected.len(), "cut at {cut}");
        assert_eq!(got, expected, "cut at {cut}");
    }
}

#[test]
fn cut_tape_reports_where_it_ends_and_keeps_its_metadata() {
    let dir = calib_testdata::scratch("cut_tape_meta");
    let path = dir.join("drive.mcap");
    common::write_drive(&path, 1.0, TapeOptions { chunk_size: 32 << 10, ..TapeOptions::default() });
    let full = std::fs::read(&path).unwrap();
    let tape = Tape::from_bytes(Path::new("cut.mcap"), full[..full.len() / 2].to_vec()).unwrap();
    let (offset, why) = tape.truncated().unwrap();
    assert!(*offset as usize <= full.len() / 2, "{offset}");
    assert!(why.contains("cut"), "{why}");
    assert!(tape.metadata(calib_tape::TAPE_METADATA).is_some());
    assert!(tape.topics().iter().any(|t| t.topic == "/scan" && t.count > 0));
}

#[test]
fn damaged_tapes_give_errors_with_offsets_never_panics() {
    let dir = calib_testdata::scratch("damaged_tape");
    let path = dir.join("drive.mcap");
    common::write_drive(&path, 1.0, TapeOptions { chunk_size: 32 << 10, ..TapeOptions::default() });
    let full = std::fs::read(&path).unwrap();
    // Not an MCAP file at all.
    let e = Tape::from_bytes(Path::new("x.mcap"), b"hello world, not a tape".to_vec()).err().unwrap().to_string();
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
    for round in 0..300 {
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
