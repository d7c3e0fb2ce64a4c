"""map_io reads map_server maps with map_server's rules (modes, negate, colour and alpha) and names bad files."""

import cv2
import numpy as np
import pytest

from navigation.map_io import MapFileError, load_map_yaml, occupancy_from_image

GOOD_YAML = "image: m.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def expected_value(v: float, negate: bool, occ: float, free: float, mode: str, alpha: float = 255.0) -> int:
    """map_server's documented rule for one (channel-averaged) pixel."""
    if negate:
        v = 255.0 - v
    if mode == "raw":
        return int(v) - 256 if int(v) > 127 else int(v)
    p = (255.0 - v) / 255.0
    if p > occ:
        return 100
    if p < free:
        return 0
    if mode == "trinary" or alpha < 1.0:
        return -1
    return int(1 + 98 * (p - free) / (occ - free))


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [False, True])
def test_grey_pixels_follow_the_rule(mode, negate):
    image = np.arange(256, dtype=np.uint8).reshape(16, 16)
    got = occupancy_from_image(image, negate, 0.65, 0.196, mode)
    want = np.array([[expected_value(v, negate, 0.65, 0.196, mode) for v in row] for row in image], np.int8)
    assert np.array_equal(got, want[::-1])


def test_colour_image_averages_channels_and_alpha_marks_unknown_in_scale_mode():
    rgba = np.array([[[200, 100, 0, 255], [90, 90, 90, 0], [255, 255, 255, 255]]], np.uint8)
    scale = occupancy_from_image(rgba, False, 0.65, 0.196, "scale")[0]
    assert scale[0] == expected_value(100.0, False, 0.65, 0.196, "scale")
    assert scale[1] == -1  # transparent, in the band between the thresholds
    assert scale[2] == 0
    trinary = occupancy_from_image(rgba, False, 0.65, 0.196, "trinary")[0]
    assert trinary[1] == expected_value((90 * 3 + 0) / 4.0, False, 0.65, 0.196, "trinary")


def test_png_map_loads_with_rows_flipped_and_origin(tmp_path):
    image = np.full((3, 4), 254, np.uint8)
    image[0, 0] = 0  # top-left of the picture: the last grid row
    cv2.imwrite(str(tmp_path / "m.png"), image)
    (tmp_path / "m.yaml").write_text(GOOD_YAML.replace("[0.0, 0.0, 0.0]", "[-1.0, 2.0, 0.5]"))
    grid = load_map_yaml(tmp_path / "m.yaml")
    assert grid.data.shape == (3, 4) and grid.data[2, 0] == 100 and (grid.data == 0).sum() == 11
    assert (grid.origin_x, grid.origin_y, grid.origin_yaw, grid.resolution) == (-1.0, 2.0, 0.5, 0.05)


@pytest.mark.parametrize(
    "text,problem",
    [
        (None, "map file not found"),
        ("image: [unclosed\n", "not valid YAML"),
        ("- 1\n", "a map YAML must be a mapping"),
        (GOOD_YAML.replace("resolution: 0.05\n", ""), "missing required key 'resolution'"),
        (GOOD_YAML.replace("0.05", "-0.05"), "resolution must be positive"),
        (GOOD_YAML.replace("0.05", "fine"), "resolution must be a finite number"),
        (GOOD_YAML.replace("[0.0, 0.0, 0.0]", "[0.0, 0.0]"), "origin must be a list [x, y, yaw]"),
        (
            GOOD_YAML.replace("free_thresh: 0.196", "free_thresh: 0.9"),
            "need 0 <= free_thresh <= occupied_thresh",
        ),
        (GOOD_YAML.replace("negate: 0", "negate: 2"), "negate must be 0 or 1"),
        (GOOD_YAML + "mode: fancy\n", "unknown mode 'fancy'"),
        (GOOD_YAML, "image file not found"),
    ],
)
def test_bad_map_files_are_named(tmp_path, text, problem):
    path = tmp_path / "m.yaml"
    if text is not None:
        path.write_text(text)
    with pytest.raises(MapFileError) as info:
        load_map_yaml(path)
    assert str(path) in str(info.value) and problem in str(info.value)


def test_unreadable_image_is_named(tmp_path):
    (tmp_path / "m.png").write_bytes(b"not a picture")
    (tmp_path / "m.yaml").write_text(GOOD_YAML)
    with pytest.raises(MapFileError, match="cannot read image"):
        load_map_yaml(tmp_path / "m.yaml")
