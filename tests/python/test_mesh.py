"""vrf.read and vrf.Mesh: NumPy views of a file's mesh without copies, checked against the file's
own text, and meshes built from NumPy arrays."""
import gc
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

import vrf


def vtu_array(path, name):
    """The values of the ascii DataArray `name` of a .vtu, parsed from the XML text here."""
    for element in ElementTree.parse(path).iter("DataArray"):
        if element.get("Name") == name:
            # element.text: the numbers only (InformationKey children follow them).
            values = element.text.split()
            components = int(element.get("NumberOfComponents", "1"))
            array = np.array(values, dtype=np.float64)
            return array.reshape(-1, components) if components > 1 else array
    raise KeyError(name)


def test_read_box_ascii_counts_points_and_velocity_match_the_file(tests_dir):
    path = tests_dir / "data/real/box_ascii.vtu"
    mesh = vrf.read(path)
    piece = next(ElementTree.parse(path).iter("Piece"))
    assert mesh.node_count == int(piece.get("NumberOfPoints")) == 36
    assert mesh.cell_count == int(piece.get("NumberOfCells")) == 12
    assert mesh.format == "vtu"

    points = mesh.points
    assert points.shape == (36, 3) and points.dtype == np.float32
    expected_points = vtu_array(path, "Points")
    np.testing.assert_array_equal(points, expected_points.astype(np.float32))

    velocity = mesh.point_data["U"]
    assert velocity.shape == (36, 3) and velocity.dtype == np.float32
    np.testing.assert_array_equal(velocity, vtu_array(path, "U").astype(np.float32))
    # Node 1's velocity as the file's first line of U reads it: "0 0 0.5 0 -0.5 0.5".
    assert tuple(velocity[1]) == (0.0, -0.5, 0.5)

    connectivity = vtu_array(path, "connectivity").astype(np.int64).reshape(-1, 8)
    assert mesh.cells.dtype == np.uint32
    np.testing.assert_array_equal(mesh.cells, connectivity)
    np.testing.assert_array_equal(mesh.cell_data["cell_id"], np.arange(12, dtype=np.float32))


def test_views_share_the_mesh_memory_and_keep_it_alive(tests_dir):
    mesh = vrf.read(str(tests_dir / "data/real/box_ascii.vtu"))
    first, second = mesh.points, mesh.points
    assert first.base is mesh  # a view owned by the Mesh, not a copy
    assert first.ctypes.data == second.ctypes.data
    assert np.shares_memory(mesh.point_data["U"], mesh.point_data["U"])
    assert not first.flags.writeable
    with pytest.raises(ValueError):
        first[0, 0] = 1.0
    expected = first.copy()
    del mesh, second
    gc.collect()
    np.testing.assert_array_equal(first, expected)  # the view holds the mesh


def unit_hex(velocity_of):
    """One unit cube in VTK_HEXAHEDRON order with point array velocity = velocity_of(x, y, z)."""
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
                       dtype=np.float64)
    velocity = np.array([velocity_of(*p) for p in corners])
    return vrf.Mesh(corners, np.arange(8).reshape(1, 8), point_data={"velocity": velocity})


def test_mesh_from_numpy_keeps_values_and_derive_gives_the_linear_gradient():
    # u = A x with a known constant gradient A; the corner-weighted nodal gradient of a trilinear
    # cell reproduces a linear field exactly.
    a = np.array([[0.0, 1.0, 0.0], [-0.5, 0.0, 0.25], [0.0, 0.0, 0.3]])
    mesh = unit_hex(lambda x, y, z: a @ np.array([x, y, z]))
    assert mesh.node_count == 8 and mesh.cell_count == 1
    assert mesh.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    np.testing.assert_array_equal(mesh.point_data["velocity"][6], np.float32(a @ [1, 1, 1]))

    derived = vrf.derive(mesh, derived="speed")
    gradient = derived.point_data["velocity_gradient"]
    assert gradient.shape == (8, 9)
    np.testing.assert_allclose(gradient, np.tile(a.reshape(9), (8, 1)), atol=1e-6)
    np.testing.assert_allclose(derived.point_data["speed"],
                               np.linalg.norm(mesh.point_data["velocity"], axis=1), rtol=1e-6)


def test_bad_arrays_raise_input_error_naming_the_place():
    with pytest.raises(vrf.InputError, match=r"^vrf\.Mesh: points: has shape \(4, 2\), expected \(N, 3\)$"):
        vrf.Mesh(np.zeros((4, 2)), np.zeros((1, 8), dtype=np.int32))
    with pytest.raises(vrf.InputError, match=r"^vrf\.Mesh: cells: must hold integer node ids$"):
        vrf.Mesh(np.zeros((8, 3)), np.zeros((1, 8)))
    with pytest.raises(vrf.InputError, match=r"node"):  # node id 8 of 8 nodes: out of range
        vrf.Mesh(np.zeros((8, 3)), np.array([[1, 2, 3, 4, 5, 6, 7, 8]]))
    # An inverted cell (top and bottom swapped) fails validation like a file would.
    corners = np.array([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1], [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    with pytest.raises(vrf.InputError, match=r"^vrf\.Mesh: validation: "):
        vrf.Mesh(corners, np.arange(8).reshape(1, 8))
    kept = vrf.Mesh(corners, np.arange(8).reshape(1, 8), invalid="warn")
    assert kept.cell_count == 1 and kept.warnings
    assert issubclass(vrf.InputError, ValueError)


def test_missing_file_raises_the_cli_message(tmp_path, vrf_cli):
    missing = tmp_path / "missing.vtu"
    cli = vrf_cli("derive", missing, "-o", tmp_path / "out.vtu")
    assert cli.returncode == 1
    line = cli.stderr.strip()
    assert line.startswith("vrf: error: ")
    with pytest.raises(vrf.InputError) as error:
        vrf.read(missing)
    assert str(error.value) == line[len("vrf: error: "):]
    with pytest.raises(vrf.InputError) as error:
        vrf.render(missing)
    assert str(error.value) == line[len("vrf: error: "):]
