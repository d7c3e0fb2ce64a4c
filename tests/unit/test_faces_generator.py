"""Procedural faces: Haar-detectable at Kinect sizes, deterministic, distinct, hair visible; images and gallery."""

import cv2
import numpy as np
import pytest

from erazem_world import load_world
from erazem_world.faces import (
    FACE_HEIGHT_FRACTION,
    FACE_PICTURE_SIZE_M,
    face_image,
    face_traits,
    generate_face,
)
from erazem_world.gallery import face_gallery
from erazem_world.world import FaceSpec, Person

FACE_HEIGHTS_PX = (45, 60, 80, 100, 120, 180)
"""Face heights in a 640 x 480 Kinect image from 2.5 m (about 43 px) to 0.6 m (about 180 px)."""
WOMAN_SEEDS = range(40)
GARGAMEL_SEEDS = range(100, 106)
WALL_GREY = 230


def haar_finds(cascade, picture: np.ndarray, face_height_px: int) -> bool:
    """Scale the picture so the face is `face_height_px` tall, hang it on a white wall, detect."""
    edge = int(round(face_height_px / FACE_HEIGHT_FRACTION))
    small = cv2.resize(picture, (edge, edge), interpolation=cv2.INTER_AREA)
    wall = np.full((3 * edge, 3 * edge, 3), WALL_GREY, np.uint8)
    wall[edge : 2 * edge, edge : 2 * edge] = small
    gray = cv2.cvtColor(wall, cv2.COLOR_RGB2GRAY)
    found = cascade.detectMultiScale(gray, scaleFactor=1.1, minNeighbors=4, minSize=(30, 30))
    centre = 1.5 * edge
    return any(
        abs(x + w / 2 - centre) < 0.25 * edge and abs(y + h / 2 - centre) < 0.3 * edge for x, y, w, h in found
    )


def test_haar_cascade_finds_at_least_95_percent_at_kinect_sizes():
    cascade = cv2.CascadeClassifier(cv2.data.haarcascades + "haarcascade_frontalface_default.xml")
    faces = [generate_face(s) for s in WOMAN_SEEDS] + [
        generate_face(s, look="gargamel") for s in GARGAMEL_SEEDS
    ]
    results = [haar_finds(cascade, face, h) for face in faces for h in FACE_HEIGHTS_PX]
    rate = float(np.mean(results))
    assert rate >= 0.95, f"Haar found {rate:.1%} of {len(results)} faces"
    gargamel_rate = np.mean(results[len(WOMAN_SEEDS) * len(FACE_HEIGHTS_PX) :])
    assert gargamel_rate >= 0.9, f"Gargamel found in {gargamel_rate:.0%}"


def test_face_heights_cover_kinect_range():
    fx = 554.3  # 60 degree horizontal FOV at 640 px (docs/simulator.md)
    face_m = FACE_PICTURE_SIZE_M * FACE_HEIGHT_FRACTION
    assert abs(fx * face_m / 2.5 - FACE_HEIGHTS_PX[0]) < 5
    assert abs(fx * face_m / 0.6 - FACE_HEIGHTS_PX[-1]) < 5


def test_deterministic_and_shape():
    a = generate_face(5, "dark", "long", size_px=128)
    assert a.shape == (128, 128, 3) and a.dtype == np.uint8
    assert np.array_equal(a, generate_face(5, "dark", "long", size_px=128))
    assert not np.array_equal(a, generate_face(5, "bright", "long", size_px=128))


def test_identities_differ_visibly():
    faces = [generate_face(s, "dark", "long", size_px=128).astype(float) for s in range(8)]
    for i in range(len(faces)):
        for j in range(i):
            difference = np.abs(faces[i] - faces[j]).mean()
            assert difference > 8.0, f"seeds {i} and {j} differ by only {difference:.1f} grey levels"
    shape_traits = (
        "face_half_width",
        "jaw_narrowing",
        "eye_spacing",
        "eye_size",
        "nose_length",
        "nose_width",
    )
    shape_traits += ("mouth_width", "lip_thickness", "brow_thickness", "brow_arch")
    table = np.array([[getattr(face_traits(s), name) for name in shape_traits] for s in range(20)])
    spread = (table - table.min(axis=0)) / np.ptp(table, axis=0)
    for i in range(len(table)):
        for j in range(i):
            differing = (np.abs(spread[i] - spread[j]) > 0.15).sum()
            assert differing >= 3, f"seeds {i} and {j} differ visibly in only {differing} face features"


def _hair_fraction(image: np.ndarray, traits, rows: slice, columns: slice) -> float:
    """Fraction of pixels in the region whose colour is within reach of the hair colour."""
    region = image[rows, columns].astype(float) / 255.0
    return float((np.abs(region - traits.hair).max(axis=2) < 0.2).mean())


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_long_hair_reaches_below_the_chin_short_does_not(seed):
    size = 256
    for colour in ("bright", "dark"):
        long_face, short_face = (
            generate_face(seed, colour, style, size_px=size) for style in ("long", "short")
        )
        t = face_traits(seed, colour, "long")
        chin_row = int((t.face_centre_v + t.face_half_height + 1.0) / 2.0 * size)
        outer = int((t.face_half_width * 1.05 + 1.0) / 2.0 * size)
        rows, columns = slice(chin_row + 4, chin_row + 14), slice(outer, outer + 8)
        assert _hair_fraction(long_face, t, rows, columns) > 0.5, colour
        assert _hair_fraction(short_face, face_traits(seed, colour, "short"), rows, columns) < 0.1, colour


def test_hair_colour_is_visible_as_brightness():
    for seed in range(10):
        luminance = np.array([0.299, 0.587, 0.114])
        bright = face_traits(seed, "bright").hair @ luminance
        dark = face_traits(seed, "dark").hair @ luminance
        assert bright > 0.55 and dark < 0.3, seed


def test_gargamel_has_his_own_look():
    g = face_traits(7, look="gargamel")
    women = [face_traits(s) for s in range(20)]
    assert g.nose_width > max(w.nose_width for w in women)
    assert g.brow_thickness > max(w.brow_thickness for w in women)
    with pytest.raises(ValueError, match="unknown face look"):
        generate_face(1, look="troll")


def test_face_image_reads_a_file_as_rgb_square(tmp_path):
    bgr = np.zeros((60, 80, 3), np.uint8)
    bgr[:, :, 2] = 200  # red in BGR
    path = tmp_path / "face.png"
    cv2.imwrite(str(path), bgr)
    person = Person("w", "woman", FaceSpec(image=path), 0, 0, 0.35, 0, "dark", "long", "red", True)
    image = face_image(person, size_px=64)
    assert image.shape == (64, 64, 3) and image[..., 0].mean() == pytest.approx(200, abs=1)
    assert image[..., 2].max() == 0


def test_face_image_generates_with_person_attributes_and_gargamel_look():
    woman = Person(
        "w", "woman", FaceSpec(generate={"seed": 9}), 0, 0, 0.35, 0, "bright", "short", "red", True
    )
    assert np.array_equal(face_image(woman, 96), generate_face(9, "bright", "short", size_px=96))
    gargamel = Person("g", "gargamel", FaceSpec(generate={"seed": 9}), 0, 0, 0.35, 0)
    assert np.array_equal(face_image(gargamel, 96), generate_face(9, look="gargamel", size_px=96))


def test_gallery_holds_what_the_robot_may_know():
    world = load_world("default")
    gallery = face_gallery(world, size_px=64)
    assert [e.id for e in gallery] == [p.id for p in world.people]
    for entry, person in zip(gallery, world.people):
        assert entry.role == person.role and entry.image.shape == (64, 64, 3)
        assert (entry.hair_colour, entry.hairstyle) == (person.hair_colour, person.hairstyle)
        assert not hasattr(entry, "x") and not hasattr(entry, "favourite_colour")
