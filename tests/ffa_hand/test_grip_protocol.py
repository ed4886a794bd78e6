"""Protocol of the 000 grip-state networks: splits (grip_protocol), windows and pairs
(grip_pairs), stability estimate and accuracy (grip_scoring)."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from workbench.devices.ffa_hand import grip_pairs as gw
from workbench.devices.ffa_hand import grip_protocol as gp
from workbench.devices.ffa_hand import grip_scoring as gs
from workbench.devices.ffa_hand.grip_dataset import GripDataset, load_dataset
from workbench.devices.ffa_hand.grip_dataset_writer import write_dataset

PRESSURES = (50, 80, 120)
T = 60  # samples per trial (tiny)


def label_of(obj: int, kpa: int, trial: int, n: int = T) -> np.ndarray:
    """Hand-made labels: piecewise states that differ between objects, pressures and trials."""
    s = np.arange(n)
    return ((obj + kpa // 10 + trial + s // 15) % 3).astype(int)


def make_trial(obj: int, kpa: int, trial: int, n: int = T) -> dict:
    rng = np.random.default_rng(1000 * obj + kpa + trial)
    return {
        "object": obj,
        "pressure_kpa": kpa,
        "trial": trial,
        "seed": 1000 * obj + kpa + trial,
        "time": (np.arange(n) * 0.01).tolist(),
        # taxels 0-3 hold sample, object, pressure, trial: a window shows where it came from
        "taxel_voltage": np.column_stack(
            [np.arange(n), np.full((n, 3), (obj, kpa, trial)), rng.uniform(0, 3.3, (n, 16))]
        ).tolist(),
        "imu_accel": np.tile([0.0, 0.0, 9.81], (n, 1)).tolist(),
        "chamber_pressure": np.full((n, 5), kpa * 1e3).tolist(),
        "label": label_of(obj, kpa, trial, n).tolist(),
        "phase": np.repeat([0, 1, 2], [n // 3, n // 3, n - 2 * (n // 3)]).tolist(),
        "success": obj != 20,
        "lift_height": 0.05,
        "max_tilt": 0.1,
    }


@pytest.fixture(scope="module")
def full(tmp_path_factory: pytest.TempPathFactory) -> GripDataset:
    """20 objects x 3 pressures x 5 trials, written and loaded through the dataset API."""
    trials = [make_trial(o, p, t) for o in range(1, 21) for p in PRESSURES for t in range(5)]
    return load_dataset(write_dataset(trials, tmp_path_factory.mktemp("ds") / "full", {}))


@pytest.fixture(scope="module")
def split(full: GripDataset) -> gp.Split:
    return gp.split_trials(full, seed=3)


def cell_counts(split: gp.Split, part: str) -> Counter:
    return Counter(split.keys[r][:2] for r in split.part(part))


# --- split --------------------------------------------------------------------------------------


def test_split_sizes_per_object_and_pressure(split: gp.Split) -> None:
    train, val, test = (cell_counts(split, p) for p in ("train", "val", "test"))
    for o in range(1, 21):
        for p in PRESSURES:
            if o in gp.FIRST_SET:
                assert train[(o, p)] + val[(o, p)] == 4
                assert val[(o, p)] in (0, 1)
                assert test[(o, p)] == 1
            else:
                assert (train[(o, p)], val[(o, p)], test[(o, p)]) == (1, 0, 4)
    # 20 % of the first set's 120 training trials, one per drawn cell
    assert len(split.val) == 24
    assert len(split.train) + len(split.val) == 10 * 3 * 4 + 10 * 3 * 1
    assert len(split.test) == 10 * 3 * 1 + 10 * 3 * 4
    assert sorted(split.train + split.val + split.test) == list(range(300))


def test_no_test_trial_in_training_or_validation(split: gp.Split) -> None:
    gp.assert_no_leak(split)
    assert not set(split.test) & (set(split.train) | set(split.val))
    assert not set(split.train) & set(split.val)
    keys = {p: {split.keys[r] for r in split.part(p)} for p in ("train", "val", "test")}
    assert not keys["test"] & (keys["train"] | keys["val"])


def test_leak_is_refused(split: gp.Split) -> None:
    with pytest.raises(gp.LeakError, match="in both 'train' and 'test'"):
        gp.Split(**{**split.__dict__, "test": (*split.test, split.train[0])})
    with pytest.raises(gp.LeakError, match="in both 'train' and 'val'"):
        gp.Split(**{**split.__dict__, "val": (*split.val, split.train[0])})


def test_split_deterministic_for_a_seed(full: GripDataset, split: gp.Split) -> None:
    again = gp.split_trials(full, seed=3)
    assert (again.train, again.val, again.test) == (split.train, split.val, split.test)
    other = gp.split_trials(full, seed=4)
    assert (other.train, other.val, other.test) != (split.train, split.val, split.test)
    # a seeded draw, not the lowest indices: some first-set cell tests a trial other than 4
    assert any(split.keys[r][2] != 4 for r in split.test if split.keys[r][0] in gp.FIRST_SET)


def test_cell_draw_independent_of_other_objects(full: GripDataset, split: gp.Split) -> None:
    """A cell's train/test draw depends only on (seed, object, pressure)."""
    sub = full.select(objects=[1, 9, 19, 20])
    small = gp.split_trials(sub, 3, first_set=(1, 19, 20), second_set=(9,))

    def tested(s: gp.Split, objects: tuple[int, ...]) -> set:
        return {s.keys[r] for r in s.test if s.keys[r][0] in objects}

    assert tested(small, (1, 9, 19, 20)) == tested(split, (1, 9, 19, 20))


def test_split_roles(split: gp.Split) -> None:
    assert split.query_objects == tuple(range(1, 19))
    q, r = split.pairing_rows("train")
    assert set(split.keys[i][0] for i in q) == set(range(1, 19))
    assert set(split.keys[i][0] for i in r) == {19, 20}
    assert set(r) <= set(split.train)
    qt, rt = split.pairing_rows("test")
    assert set(qt) | set(rt) <= set(split.test)
    qv, rv = split.pairing_rows("val")
    assert set(qv) <= set(split.val) and set(rv) <= set(split.train)
    assert {split.keys[i][0] for i in split.lstm_rows("train")} == set(range(1, 21))
    assert {split.keys[i][0] for i in split.lstm_rows("test")} == set(range(1, 19))
    roles = Counter(row["role"] for row in split.table())
    assert roles == {"train": 126, "val": 24, "test": 150}


def test_missing_trials_raise_clear_error(full: GripDataset) -> None:
    few = full.select(trials=[0, 1, 2, 3])  # 4 trials per pressure: none left to test
    with pytest.raises(ValueError, match=r"\(object 1, 50 kPa\) has 4 of >= 5 \(first set\)"):
        gp.split_trials(few, 0)
    no_obj = full.select(objects=[o for o in range(1, 21) if o != 12])
    with pytest.raises(ValueError, match=r"objects \[12\] are missing entirely"):
        gp.split_trials(no_obj, 0)


def test_quick_dataset_is_refused(full: GripDataset) -> None:
    ds = full.select(objects=[5, 6, 19, 20], trials=[0])  # the --quick dataset's shape
    with pytest.raises(ValueError, match="missing entirely") as err:
        gp.split_trials(ds, 0)
    assert "(object 5, 50 kPa) has 1 of >= 5" in str(err.value)


def test_bad_seed(full: GripDataset) -> None:
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        gp.split_trials(full, -1)


# --- windows and pairs --------------------------------------------------------------------------


def test_lstm_windows(full: GripDataset, split: gp.Split) -> None:
    rows = split.lstm_rows("test")[:3]
    X, y, idx = gw.lstm_windows(full, rows, length=50, stride=5)
    assert X.shape == (3 * 3, 50, 20) and X.dtype == np.float32  # starts 0, 5, 10
    assert idx.start.tolist() == [0, 5, 10] * 3
    for m in range(len(idx)):
        o, p, t = full.keys()[idx.row[m]]
        assert (idx.object[m], idx.pressure_kpa[m], idx.trial[m]) == (o, p, t)
        assert y[m] == label_of(o, p, t)[idx.start[m] + 49]
        np.testing.assert_array_equal(X[m, :, 0], np.arange(50) + idx.start[m])
        np.testing.assert_array_equal(X[m, 0, 1:4], (o, p, t))
    X1, y1, _ = gw.lstm_windows(full, rows[:1])
    Xd, yd, _ = full.select(*full.keys()[rows[0]]).windows(50, 1)
    np.testing.assert_array_equal(X1, Xd)
    np.testing.assert_array_equal(y1, yd)


def test_triplets_time_aligned_same_pressure_targets(full: GripDataset, split: gp.Split) -> None:
    q, r = split.pairing_rows("train")
    trip = gw.triplets(full, q, r, length=50, stride=1)
    assert len(trip) == len(q) * 11  # 60 - 50 + 1 windows per trial
    assert trip.references == (19, 20)
    for k, ref_obj in enumerate((19, 20)):
        ref = trip.reference[k]
        np.testing.assert_array_equal(ref.start, trip.query.start)
        np.testing.assert_array_equal(ref.pressure_kpa, trip.query.pressure_kpa)
        assert set(ref.object.tolist()) == {ref_obj}
        assert set(ref.row.tolist()) <= set(r)
        # targets against the hand-made labels, recomputed from the keys
        for m in range(0, len(trip), 7):
            qk, rk = full.keys()[trip.query.row[m]], full.keys()[ref.row[m]]
            s = trip.query.start[m] + 49
            want = int(label_of(*qk)[s] == label_of(*rk)[s])
            assert trip.target[m, k] == want
    assert set(np.unique(trip.target).tolist()) == {0, 1}
    # windows hold the trials they claim, at the same sample
    sel = np.arange(0, len(trip), 13)
    xq, xr = trip.query_windows(full, sel), trip.reference_windows(full, 1, sel)
    np.testing.assert_array_equal(xq[:, :, 0], xr[:, :, 0])  # same samples
    np.testing.assert_array_equal(xq[:, 0, 0], trip.query.start[sel])
    np.testing.assert_array_equal(xq[:, 0, 2], xr[:, 0, 2])  # same pressure
    np.testing.assert_array_equal(xr[:, 0, 1], 20)
    np.testing.assert_array_equal(xq[:, 0, 1], trip.query.object[sel])


def test_round_robin_reference_trials(full: GripDataset, split: gp.Split) -> None:
    q, r = split.pairing_rows("train")
    trip = gw.triplets(full, q, r, length=50, stride=11)  # one window per trial
    for p in PRESSURES:
        at_p = trip.query.pressure_kpa == p
        ref_trials = sorted(i for i in r if full.keys()[i][0] == 19 and full.keys()[i][1] == p)
        used = trip.reference[0].row[at_p].tolist()
        assert used == [ref_trials[i % len(ref_trials)] for i in range(len(used))]


def test_siamese_pairs_cycle_both_references(full: GripDataset, split: gp.Split) -> None:
    q, r = split.pairing_rows("test")
    pairs = gw.siamese_pairs(full, q, r, length=50, stride=2)
    trip = gw.triplets(full, q, r, length=50, stride=2)
    assert len(pairs) == 2 * len(trip)
    assert pairs.reference_object[:4].tolist() == [19, 20, 19, 20]
    np.testing.assert_array_equal(pairs.query.row[0::2], pairs.query.row[1::2])
    np.testing.assert_array_equal(pairs.query.start, pairs.reference.start)
    np.testing.assert_array_equal(pairs.query.pressure_kpa, pairs.reference.pressure_kpa)
    np.testing.assert_array_equal(pairs.reference.object, pairs.reference_object)
    np.testing.assert_array_equal(pairs.target, trip.target.reshape(-1))
    np.testing.assert_array_equal(pairs.target, pairs.query.state == pairs.reference.state)
    # test pairs use only test trials, training pairs only training trials
    assert pairs.rows <= set(split.test)
    tq, tr = split.pairing_rows("train")
    assert gw.siamese_pairs(full, tq, tr, stride=11).rows <= set(split.train)
    assert pairs.query_windows(full, np.array([0, 1])).shape == (2, 50, 20)


def test_pair_errors(full: GripDataset, split: gp.Split) -> None:
    q, r = split.pairing_rows("train")
    with pytest.raises(ValueError, match="is of a reference object"):
        gw.triplets(full, r, r)
    with pytest.raises(ValueError, match="is not of the references"):
        gw.triplets(full, q, q)
    only_50 = [i for i in r if full.keys()[i][1] == 50]
    with pytest.raises(ValueError, match="no trial of reference object 19 at 80 kPa"):
        gw.triplets(full, q, only_50)


def test_misaligned_time_refused(tmp_path: Path) -> None:
    a, b, c = make_trial(1, 50, 0), make_trial(19, 50, 0), make_trial(20, 50, 0)
    b["time"] = (np.arange(T) * 0.01 + 0.5).tolist()
    ds = load_dataset(write_dataset([a, b, c], tmp_path / "d", {}))
    with pytest.raises(ValueError, match="cannot be time-aligned"):
        gw.triplets(ds, [0], [1, 2])


# --- stability estimate and accuracy ------------------------------------------------------------


def test_stability_rules_on_hand_values() -> None:
    p19 = [0.9, 0.2, 0.1, 0.9, 0.1, 0.8, 0.7, 0.6, 0.6, 0.5]
    p20 = [0.1, 0.8, 0.2, 0.6, 0.1, 0.9, 0.7, 0.1, 0.6, 0.49]
    s19 = [0, 0, 0, 0, 0, 0, 0, 1, 1, 2]
    s20 = [2, 2, 2, 2, 0, 1, 1, 1, 1, 0]
    want = [
        0,  # similar to 19 only -> 19's state
        2,  # similar to 20 only -> 20's state
        1,  # similar to neither, states 0 and 2 -> the third state 1
        0,  # similar to both -> the higher p (19)
        gs.UNKNOWN,  # equal states (0, 0), similar to neither -> undecidable
        1,  # both similar, 20 higher
        1,  # both similar, exact tie -> the less stable state
        1,  # equal states (1, 1), similar to one -> 1
        1,  # equal states, both similar
        2,  # p = threshold counts as similar; 0.49 not
    ]
    got = gs.stability_from_siamese(p19, p20, s19, s20)
    assert got.tolist() == want
    trip = gs.stability_from_triplet(np.column_stack([p19, p20]), s19, s20)
    assert trip.tolist() == want
    with pytest.raises(ValueError, match="probabilities must be in"):
        gs.stability_from_siamese([1.2], [0.1], [0], [1])
    with pytest.raises(ValueError, match="states must be"):
        gs.stability_from_siamese([0.5], [0.1], [3], [1])


def _index(obj, kpa, state) -> gw.WindowIndex:
    n = len(obj)
    z = np.zeros(n, dtype=np.int64)
    return gw.WindowIndex(
        row=z,
        object=np.asarray(obj),
        pressure_kpa=np.asarray(kpa),
        trial=z,
        start=z,
        state=np.asarray(state),
    )


def test_state_and_lstm_accuracy_on_hand_values() -> None:
    # object 1 @ 50: 3 of 4 right; object 1 @ 80: 1 of 1; object 9 @ 50: 0 of 1; object 19 excluded
    idx = _index([1, 1, 1, 1, 1, 9, 19], [50, 50, 50, 50, 80, 50, 50], [0, 1, 2, 2, 1, 0, 0])
    pred = np.array([0, 1, 2, 0, 1, 2, 0])
    table = gs.state_accuracy(pred, idx)
    assert table.cell(1, 50) == 0.75 and table.cell(1, 80) == 1.0 and table.cell(9, 50) == 0.0
    assert 19 not in table.object.tolist()
    assert table.overall == pytest.approx((0.75 + 1.0 + 0.0) / 3)  # mean over cells
    assert table.pooled == pytest.approx(4 / 6)  # over windows
    probs = np.eye(3)[pred] * 0.8 + 0.1
    lstm = gs.lstm_accuracy(probs, idx)
    np.testing.assert_array_equal(lstm.accuracy, table.accuracy)
    assert set(lstm.reference.tolist()) == {0}
    # UNKNOWN counts wrong
    assert gs.state_accuracy(np.full(7, gs.UNKNOWN), idx).pooled == 0.0


def test_siamese_and_triplet_accuracy_on_hand_values() -> None:
    q = _index([1, 1, 1, 1, 2, 2], [50] * 6, [0, 0, 1, 1, 2, 2])
    ref = _index([19, 20] * 3, [50] * 6, [0, 1, 0, 1, 0, 0])
    target = (q.state == ref.state).astype(np.int64)  # [1, 0, 0, 1, 0, 0]
    pairs = gw.Pairs(query=q, reference=ref, reference_object=ref.object, length=50, target=target)
    p = np.array([0.9, 0.4, 0.6, 0.7, 0.2, 0.5])  # decisions 1 0 1 1 0 1
    table = gs.siamese_accuracy(p, pairs)
    assert table.cell(1, 50, 19) == 0.5  # pairs 0 (right) and 2 (wrong)
    assert table.cell(1, 50, 20) == 1.0  # pairs 1, 3 right
    assert table.cell(2, 50, 19) == 1.0  # pair 4 right
    assert table.cell(2, 50, 20) == 0.0  # pair 5 wrong
    assert table.overall == pytest.approx(0.625)
    assert table.pooled == pytest.approx(4 / 6)
    p1, p2, s1, s2 = gs.siamese_probabilities(pairs, p)
    assert p1.tolist() == [0.9, 0.6, 0.2] and s2.tolist() == [1, 1, 0]
    # window 0: similar to 19 only -> 0; window 1: both similar, 20 higher -> 1; window 2:
    # both references stable, judged similar to 20 (p = 0.5, a wrong decision) -> 0
    assert gs.stability_from_siamese(p1, p2, s1, s2).tolist() == [0, 1, 0]

    qt = _index([1, 1, 2], [50] * 3, [0, 1, 2])
    trip = gw.Triplets(
        query=qt,
        reference=(_index([19] * 3, [50] * 3, [0, 0, 0]), _index([20] * 3, [50] * 3, [1, 1, 0])),
        references=(19, 20),
        length=50,
        target=np.array([[1, 0], [0, 1], [0, 0]]),
    )
    pt = np.array([[0.9, 0.4], [0.6, 0.7], [0.2, 0.5]])
    tt = gs.triplet_accuracy(pt, trip)
    assert tt.cell(1, 50, 19) == 0.5 and tt.cell(1, 50, 20) == 1.0
    assert tt.cell(2, 50, 19) == 1.0 and tt.cell(2, 50, 20) == 0.0
    assert tt.overall == table.overall
    with pytest.raises(ValueError, match="no window of a query object"):
        gs.triplet_accuracy(pt, trip, exclude=(1, 2))


def test_no_torch_import() -> None:
    """The protocol is pure numpy: importing it (split, pairs, scoring) must not import torch."""
    code = (
        "import sys, workbench.devices.ffa_hand.grip_protocol, "
        "workbench.devices.ffa_hand.grip_pairs, workbench.devices.ffa_hand.grip_scoring; "
        "sys.exit(1 if 'torch' in sys.modules else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
