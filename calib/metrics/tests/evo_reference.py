"""Prints evo's ATE (translation, rotation), RPE (delta 1 frame and 0.05 m) and interpolated-APE statistics for one reference/estimate pair as JSON.

Usage: python3 evo_reference.py REF EST {se3,sim3}
Used by tests/evo.rs to check calib-metrics against evo (PyPI `evo`).
"""

import copy
import json
import sys

import numpy as np

from evo.core import metrics, sync
from evo.core.sync_method import SyncMethod
from evo.tools import file_interface


def stats(metric):
    s = metric.get_all_statistics()
    return {k: float(s[k]) for k in ("rmse", "mean", "median", "std", "min", "max")} | {"count": int(len(metric.error))}


def load_aligned(ref_path, est_path, align, **sync_args):
    ref = file_interface.read_tum_trajectory_file(ref_path)
    est = file_interface.read_tum_trajectory_file(est_path)
    ref, est = sync.associate_trajectories(ref, est, **sync_args)
    est = copy.deepcopy(est)
    _, _, scale = est.align(ref, correct_scale=(align == "sim3"))
    return ref, est, scale


def load_interpolated(ref_path, est_path, align, max_diff):
    ref = file_interface.read_tum_trajectory_file(ref_path)
    est = file_interface.read_tum_trajectory_file(est_path)
    ref_sparse = ref.num_poses < est.num_poses
    sparse, dense = (ref, est) if ref_sparse else (est, ref)
    t, td = sparse.timestamps, dense.timestamps
    nxt = np.clip(np.searchsorted(td, t, side="left"), 1, len(td) - 1)
    exact = td[nxt] == t
    bracketed = (t - td[nxt - 1] <= max_diff) & (td[nxt] - t <= max_diff) & (td[nxt - 1] <= t) & (t <= td[nxt])
    sparse.reduce_to_ids(np.flatnonzero(exact | bracketed))
    dense = dense.interpolate(sparse.timestamps)
    ref, est = (sparse, dense) if ref_sparse else (dense, sparse)
    est.align(ref, correct_scale=(align == "sim3"))
    return ref, est, None


def main(ref_path, est_path, align):
    ref, est, scale = load_aligned(ref_path, est_path, align, max_diff=0.01)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    ape_r = metrics.APE(metrics.PoseRelation.rotation_angle_deg)
    ape_r.process_data((ref, est))
    rpe_t = metrics.RPE(metrics.PoseRelation.translation_part, delta=1, delta_unit=metrics.Unit.frames)
    rpe_t.process_data((ref, est))
    rpe_r = metrics.RPE(metrics.PoseRelation.rotation_angle_deg, delta=1, delta_unit=metrics.Unit.frames)
    rpe_r.process_data((ref, est))
    rpe_m = metrics.RPE(metrics.PoseRelation.translation_part, delta=0.05, delta_unit=metrics.Unit.meters)
    rpe_m.process_data((ref, est))
    # The denser trajectory interpolated at the sparser one's stamps (evo: linear position), at
    # the stamps whose neighbours in the denser one are both within 0.1 s (calib-metrics' rule).
    ref_i, est_i, _ = load_interpolated(ref_path, est_path, align, 0.1)
    ape_i = metrics.APE(metrics.PoseRelation.translation_part)
    ape_i.process_data((ref_i, est_i))
    out = {
        "pairs": int(ref.num_poses),
        "scale": float(scale),
        "ate": stats(ape),
        "ate_r_deg": stats(ape_r),
        "rpe_t": stats(rpe_t),
        "rpe_r_deg": stats(rpe_r),
        "rpe_t_5cm": stats(rpe_m),
        "ate_interpolated": stats(ape_i),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main(*sys.argv[1:4])
