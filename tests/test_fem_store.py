"""fem.store: arrays kept on disk between processes, and an open model's topology read back from it."""

from __future__ import annotations

import numpy as np
import pytest

import fem
import mesh as meshpkg
from fem import store, topologies
from fem.topologies import topology

MAT = fem.Material()


@pytest.fixture()
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(store.ENV, str(tmp_path / "store"))
    topologies.TOPOLOGIES.clear()
    yield tmp_path / "store"
    topologies.TOPOLOGIES.clear()


ARRAYS = {"scalar": np.asarray(7, dtype=np.int32), "empty": np.zeros((0, 3)), "bools": np.array([True, False]),
          "matrix": np.arange(12.0).reshape(3, 4), "fortran": np.asfortranarray(np.arange(6).reshape(2, 3))}


def test_arrays_come_back_equal_and_writable(folder):
    assert store.save("probe", ("a", 1), ARRAYS)
    got = store.load("probe", ("a", 1))
    assert set(got) == set(ARRAYS)
    for k, v in ARRAYS.items():
        assert got[k].dtype == v.dtype and got[k].shape == v.shape, k
        np.testing.assert_array_equal(got[k], v)
    got["matrix"][0, 0] = -1.0  # a private copy of the file's page: the file is unchanged
    assert store.load("probe", ("a", 1))["matrix"][0, 0] == 0.0
    assert store.load("probe", ("a", 2)) is None  # another key, another file


def test_a_truncated_file_is_a_miss_and_goes(folder):
    store.save("probe", ("t",), ARRAYS)
    path = folder / store.name("probe", ("t",))
    path.write_bytes(path.read_bytes()[:100])
    assert store.load("probe", ("t",)) is None
    assert not path.exists()
    (folder / store.name("probe", ("u",))).write_bytes(b"not a store file at all")
    assert store.load("probe", ("u",)) is None


def test_the_name_follows_the_key_the_code_and_the_libraries(folder, monkeypatch):
    a = np.arange(5)
    base = store.name("topology", (a, "HexS2"))
    assert store.name("topology", (a.copy(), "HexS2")) == base
    assert store.name("topology", (a[::-1].copy(), "HexS2")) != base
    assert store.name("topology", (a.astype(np.int32), "HexS2")) != base
    assert store.name("topology", (a, "Hex2")) != base
    monkeypatch.setattr(store, "_code_digest", lambda: b"another version of the code")
    assert store.name("topology", (a, "HexS2")) != base


def test_off_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv(store.ENV, "off")
    assert store.directory() is None
    assert not store.save("probe", ("x",), ARRAYS)
    assert store.load("probe", ("x",)) is None


def test_an_unwritable_folder_leaves_the_store_out(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv(store.ENV, str(blocker / "store"))  # a folder inside a file: cannot be made
    assert store.save("probe", ("x",), ARRAYS) is False


def test_only_the_most_recent_files_are_kept(folder, monkeypatch):
    monkeypatch.setattr(store, "MAX_FILES", 3)
    for i in range(5):
        store.save("probe", (i,), {"i": np.asarray(i)})
    assert len(list(folder.glob("*.bin"))) == 3
    assert store.load("probe", (0,)) is None and store.load("probe", (4,)) is not None


def _open_turn():
    return meshpkg.build_flight(meshpkg.FlightGeometry(0.02, 0.1, 0.15), meshpkg.ThicknessProfile.constant(0.008),
                                kind="hex", radial_elements=3, thickness_layers=2, extent_deg=360.0,
                                circumferential_elements=24, engine="numpy")


def test_a_stored_topology_equals_the_built_one_and_solves_the_same(folder, monkeypatch):
    """A second process (here: an emptied in-memory cache) reads the open model's topology from the
    file: every index map equal to the built one, and the same displacement to the bit."""
    monkeypatch.setattr(topologies, "STORE_MIN_BUILD_S", 0.0)
    fm = _open_turn()
    built = topology(fm, "HexS2", "open")
    assert len(list(folder.glob("topology-*.bin"))) == 1
    loads = fem.Loads(uniform_pressure_pa=1e4)
    u_built = fem.solve(fm, MAT, loads, ends="open").dof_displacement_m
    topologies.TOPOLOGIES.clear()
    monkeypatch.setattr(topologies, "_build_topology", lambda *a, **k: pytest.fail("built again"))
    read = topology(fm, "HexS2", "open")
    a, b = topologies._topology_arrays(built), topologies._topology_arrays(read)
    assert set(a) == set(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
        assert a[k].shape == b[k].shape and (a[k].ndim == 0 or a[k].dtype == b[k].dtype), k
    u_read = fem.solve(fm, MAT, loads, ends="open").dof_displacement_m
    assert np.array_equal(u_read, u_built)


def test_a_quick_topology_is_not_stored(folder, monkeypatch):
    monkeypatch.setattr(topologies, "STORE_MIN_BUILD_S", 1e9)
    topology(_open_turn(), "HexS2", "open")
    assert not folder.exists() or not list(folder.glob("*.bin"))
