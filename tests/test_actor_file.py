"""The actor file's byte planes: lossless, deterministic, and readable beside the older
format (``baselines/actor_critic/actor_file.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.actor_critic.actor_file import (
    average_weights,
    is_packed,
    read_actor_file,
    repack_actor_file,
    write_actor_file,
)


def awkward_arrays() -> dict[str, np.ndarray]:
    """Float32 values whose bytes a lossy or sloppy codec would change: the sign of zero, a
    NaN payload, infinities, denormals, a scalar and an empty array; and non-float entries."""
    rng = np.random.default_rng(3)
    special = np.array([0.0, -0.0, np.inf, -np.inf, 1e-45, -1e-40, 3.4e38], np.float32)
    nan_payload = np.array([0x7FC01234], np.uint32).view(np.float32)
    return {
        "fc1.weight": rng.normal(size=(30, 27)).astype(np.float32),
        "special": np.concatenate([special, nan_payload]),
        "scalar": np.float32(0.25) * np.ones((), np.float32),
        "empty": np.zeros((0, 3), np.float32),
        "step": np.array(120000),
        "skill": np.array("attack"),
        "obs_scale": np.arange(5, dtype=np.float64),
    }


def test_arrays_read_back_bit_for_bit(tmp_path):
    arrays = awkward_arrays()
    write_actor_file(tmp_path / "a.npz", arrays)
    again = read_actor_file(tmp_path / "a.npz")
    assert again.keys() == arrays.keys()
    for name, value in arrays.items():
        assert again[name].dtype == value.dtype and again[name].shape == value.shape, name
        assert again[name].tobytes() == value.tobytes(), name
    assert is_packed(tmp_path / "a.npz")


def test_the_same_arrays_write_the_same_bytes(tmp_path):
    write_actor_file(tmp_path / "a.npz", awkward_arrays())
    write_actor_file(tmp_path / "b.npz", awkward_arrays())
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_weights_are_stored_as_planes_and_smaller_than_deflate(tmp_path):
    """Trained-like weights (a narrow exponent range, noisy mantissas) compress better apart."""
    rng = np.random.default_rng(0)
    weights = {"w": (rng.normal(size=(400, 300)) * 0.05).astype(np.float32)}
    write_actor_file(tmp_path / "planes.npz", weights)
    np.savez_compressed(tmp_path / "deflate.npz", **weights)
    with np.load(tmp_path / "planes.npz") as data:
        assert data["w"].dtype == np.uint8 and data["w"].shape == (4, 400, 300)
    assert (tmp_path / "planes.npz").stat().st_size < (tmp_path / "deflate.npz").stat().st_size


def test_an_older_file_reads_as_it_is_and_repacks_losslessly(tmp_path):
    arrays = awkward_arrays()
    old = tmp_path / "old.npz"
    np.savez_compressed(old, **arrays)
    assert not is_packed(old)
    assert all(read_actor_file(old)[k].tobytes() == v.tobytes() for k, v in arrays.items())
    assert repack_actor_file(old) is True and is_packed(old)
    assert all(read_actor_file(old)[k].tobytes() == v.tobytes() for k, v in arrays.items())
    before = old.read_bytes()
    assert repack_actor_file(old) is False and old.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.npz"]  # no temp file left


def test_the_format_entry_is_not_an_array_name(tmp_path):
    with pytest.raises(ValueError, match="byte_planes"):
        write_actor_file(tmp_path / "a.npz", {"byte_planes": np.zeros(2, np.float32)})


def test_averaged_weights_are_the_float32_mean_and_the_rest_the_last_snapshot():
    first = {"w": np.array([1.0, 2.0], np.float32), "step": np.array(10000)}
    second = {"w": np.array([2.0, 2.5], np.float32), "step": np.array(20000)}
    third = {"w": np.array([4.0, 1.0], np.float32), "step": np.array(30000)}
    avg = average_weights([first, second, third])
    assert avg["w"].dtype == np.float32
    np.testing.assert_array_equal(avg["w"], np.array([7 / 3, 5.5 / 3], np.float32))
    assert int(avg["step"]) == 30000
    assert average_weights([first])["w"].tobytes() == first["w"].tobytes()


def test_snapshots_of_other_shapes_are_not_averaged():
    with pytest.raises(ValueError, match="differ"):
        average_weights([{"w": np.zeros(2, np.float32)}, {"w": np.zeros(3, np.float32)}])
    with pytest.raises(ValueError, match="no snapshots"):
        average_weights([])
