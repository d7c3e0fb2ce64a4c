"""Procedural photo-like faces for the people on the walls.

Flat cartoon faces are missed by OpenCV's Haar cascade; what it keys on are
brightness transitions of a lit face: dark eye sockets under a bright forehead,
a bright nose bridge between them, a darker mouth. So each face is painted as a
lit ellipsoid (Lambert shading of its surface normal), with shaded eye sockets,
a nose shadow, lips and hair, then blurred like a photo. Every identity is drawn
from its seed: face shape, jaw, skin tone, eye spacing and size, iris colour,
nose, mouth, brows, hair shade; hair colour (bright/dark) and hairstyle
(long: reaches below the chin; short: above the ears) are visible.
Gargamel has his own look: bald crown with a dark fringe, bushy brows, a big
red nose, pale skin and stubble.

Coordinates: u to the right, v downward, both in units of half the picture
edge with (0, 0) the picture centre (the person's pose).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from erazem_world.world import HAIR_COLOURS, HAIRSTYLES, LOOKS, Person

FACE_PICTURE_SIZE_M = 0.25
"""Edge of the square picture on the wall (metres); its centre is the person's pose."""

FACE_HEIGHT_FRACTION = 0.78
"""Height of the face proper (forehead to chin) as a fraction of the picture edge, on average."""

_SKIN_TONES = np.array(
    [  # RGB in 0..1, from fair to deep
        [0.96, 0.84, 0.74],
        [0.93, 0.77, 0.64],
        [0.87, 0.69, 0.55],
        [0.80, 0.60, 0.46],
        [0.70, 0.51, 0.37],
        [0.62, 0.44, 0.32],
    ]
)
_BRIGHT_HAIR = np.array([[0.90, 0.76, 0.45], [0.86, 0.68, 0.38], [0.92, 0.82, 0.58], [0.84, 0.62, 0.36]])
_DARK_HAIR = np.array([[0.10, 0.07, 0.05], [0.22, 0.13, 0.07], [0.05, 0.05, 0.06], [0.30, 0.17, 0.09]])
_IRIS = np.array([[0.25, 0.42, 0.65], [0.35, 0.22, 0.10], [0.30, 0.48, 0.30], [0.45, 0.32, 0.18]])
_LIGHT_DIRECTION = np.array([-0.35, -0.45, 0.82])
HAIR_CONTRAST = 0.3
"""Least difference (any RGB channel, 0..1) of background and clothes from the hair, so hair stays visible."""


@dataclass(frozen=True)
class FaceTraits:
    """Everything that makes one identity look like itself."""

    look: str
    hair_colour: str
    hairstyle: str
    face_half_width: float
    face_half_height: float
    face_centre_v: float
    jaw_narrowing: float
    skin: np.ndarray
    hair: np.ndarray
    brow: np.ndarray
    iris: np.ndarray
    eye_spacing: float
    eye_height: float
    eye_size: float
    brow_thickness: float
    brow_arch: float
    nose_length: float
    nose_width: float
    mouth_width: float
    lip_thickness: float
    lip_colour: np.ndarray
    background_top: np.ndarray
    background_bottom: np.ndarray
    clothes: np.ndarray


def face_traits(
    seed: int, hair_colour: str | None = None, hairstyle: str | None = None, look: str = "woman"
) -> FaceTraits:
    """Draw an identity's traits from its seed; given hair attributes override the random ones."""
    if look not in LOOKS:
        raise ValueError(f"unknown face look {look!r} (expected one of: {', '.join(LOOKS)})")
    if hair_colour is not None and hair_colour not in HAIR_COLOURS:
        raise ValueError(f"unknown hair_colour {hair_colour!r} (expected one of: {', '.join(HAIR_COLOURS)})")
    if hairstyle is not None and hairstyle not in HAIRSTYLES:
        raise ValueError(f"unknown hairstyle {hairstyle!r} (expected one of: {', '.join(HAIRSTYLES)})")
    rng = np.random.default_rng(seed)
    hair_colour = hair_colour or str(rng.choice(HAIR_COLOURS))
    hairstyle = hairstyle or str(rng.choice(HAIRSTYLES))
    palette = _BRIGHT_HAIR if hair_colour == "bright" else _DARK_HAIR
    hair = palette[rng.integers(len(palette))] * rng.uniform(0.85, 0.97)
    # Bright hair around the deepest skin tone reverses the face/surround contrast the
    # Haar cascade relies on; those two are not combined.
    tones = len(_SKIN_TONES) - (1 if hair_colour == "bright" else 0)
    skin = _SKIN_TONES[rng.integers(tones)] * rng.uniform(0.95, 1.04, size=3)
    brow = np.minimum(hair * (0.55 if hair_colour == "bright" else 0.9), skin * 0.4)
    gargamel = look == "gargamel"
    if gargamel:
        skin = np.array([0.93, 0.82, 0.74]) * rng.uniform(0.97, 1.02, size=3)
        hair = np.array([0.08, 0.07, 0.07])
        brow = hair
    bg = _unlike(rng, hair, 0.35, 0.8)
    clothes = np.array([0.15, 0.12, 0.25]) if gargamel else _unlike(rng, hair, 0.1, 0.8)
    return FaceTraits(
        look=look,
        hair_colour=hair_colour,
        hairstyle=hairstyle,
        face_half_width=rng.uniform(0.54, 0.60) if gargamel else rng.uniform(0.47, 0.56),
        face_half_height=rng.uniform(0.68, 0.74),
        face_centre_v=rng.uniform(-0.02, 0.04),
        jaw_narrowing=rng.uniform(0.05, 0.15) if gargamel else rng.uniform(0.15, 0.32),
        skin=np.clip(skin, 0, 1),
        hair=np.clip(hair, 0, 1),
        brow=np.clip(brow, 0, 1),
        iris=_IRIS[rng.integers(len(_IRIS))],
        eye_spacing=rng.uniform(0.19, 0.25),
        eye_height=rng.uniform(-0.14, -0.08),
        eye_size=rng.uniform(0.085, 0.105),
        brow_thickness=rng.uniform(0.06, 0.08) if gargamel else rng.uniform(0.03, 0.05),
        brow_arch=rng.uniform(-0.02, 0.0) if gargamel else rng.uniform(0.01, 0.05),
        nose_length=rng.uniform(0.26, 0.32) if gargamel else rng.uniform(0.19, 0.25),
        nose_width=rng.uniform(0.17, 0.21) if gargamel else rng.uniform(0.10, 0.14),
        mouth_width=rng.uniform(0.17, 0.24),
        lip_thickness=rng.uniform(0.018, 0.028) if gargamel else rng.uniform(0.03, 0.05),
        lip_colour=np.array([0.55, 0.35, 0.32])
        if gargamel
        else np.array([rng.uniform(0.6, 0.8), rng.uniform(0.2, 0.32), rng.uniform(0.25, 0.35)]),
        background_top=bg,
        background_bottom=bg * rng.uniform(0.6, 0.85),
        clothes=clothes,
    )


def _unlike(rng: np.random.Generator, hair: np.ndarray, low: float, high: float) -> np.ndarray:
    """A random colour that hair cannot be mistaken for (background, clothes)."""
    while True:
        colour = rng.uniform(low, high, size=3)
        if np.abs(colour - hair).max() >= HAIR_CONTRAST:
            return colour


class _Canvas:
    """A float RGB image with a (u, v) grid in half-picture units."""

    def __init__(self, size_px: int):
        self.size = size_px
        axis = (np.arange(size_px) + 0.5) / size_px * 2.0 - 1.0
        self.u, self.v = np.meshgrid(axis, axis)
        self.rgb = np.zeros((size_px, size_px, 3), np.float32)

    def paint(self, alpha: np.ndarray, colour: np.ndarray) -> None:
        """Blend `colour` (RGB or an H x W x 3 image) in with per-pixel `alpha` in 0..1."""
        a = np.clip(alpha, 0.0, 1.0)[..., None]
        self.rgb = self.rgb * (1.0 - a) + np.asarray(colour, np.float32) * a

    def soft(self, mask: np.ndarray, blur: float) -> np.ndarray:
        """Soften a hard 0/1 mask by a Gaussian of `blur` half-picture units."""
        sigma = max(blur * self.size / 2.0, 0.3)
        return cv2.GaussianBlur(mask.astype(np.float32), (0, 0), sigma)

    def ellipse(self, cu: float, cv: float, ru: float, rv: float) -> np.ndarray:
        """Normalised squared radius of an axis-aligned ellipse (< 1 inside)."""
        return ((self.u - cu) / ru) ** 2 + ((self.v - cv) / rv) ** 2

    def gauss(self, cu: float, cv: float, su: float, sv: float) -> np.ndarray:
        return np.exp(-0.5 * (((self.u - cu) / su) ** 2 + ((self.v - cv) / sv) ** 2))


def _face_radius(c: _Canvas, t: FaceTraits) -> np.ndarray:
    """Normalised radius of the head outline, narrowing towards the jaw (< 1 inside)."""
    dv = (c.v - t.face_centre_v) / t.face_half_height
    half_width = t.face_half_width * (1.0 - t.jaw_narrowing * np.clip(dv, 0, None) ** 2)
    return ((c.u / half_width) ** 2 + dv**2).astype(np.float32)


def _strands(c: _Canvas, rng: np.random.Generator) -> np.ndarray:
    """A brightness texture of vertical hair strands (around 1)."""
    noise = rng.normal(0.0, 1.0, (c.size // 3 + 1, c.size)).astype(np.float32)
    noise = cv2.resize(noise, (c.size, c.size), interpolation=cv2.INTER_LINEAR)
    noise = cv2.GaussianBlur(noise, (0, 0), sigmaX=max(c.size / 256, 0.5), sigmaY=c.size / 30)
    return 1.0 + 0.18 * noise / (np.abs(noise).max() + 1e-6)


def _draw_back_hair(c: _Canvas, t: FaceTraits, texture: np.ndarray) -> None:
    top = t.face_centre_v - t.face_half_height
    if t.look == "gargamel":
        return
    if t.hairstyle == "long":
        width = t.face_half_width * 1.35
        mask = (c.ellipse(0.0, top + 0.5, width, 0.62) < 1.0) | (
            (np.abs(c.u) < width * (1.0 - 0.1 * np.clip(c.v, 0, None))) & (c.v > top + 0.5) & (c.v < 0.98)
        )
    else:
        mask = c.ellipse(0.0, top + 0.42, t.face_half_width * 1.14, 0.5) < 1.0
    shade = 0.55 + 0.45 * np.clip(1.0 - np.abs(c.u) / 1.0, 0, 1)
    c.paint(c.soft(mask, 0.012), t.hair[None, None, :] * (shade * texture)[..., None])


def _draw_body(c: _Canvas, t: FaceTraits) -> None:
    chin = t.face_centre_v + t.face_half_height
    neck = (np.abs(c.u) < t.face_half_width * 0.5) & (c.v > t.face_centre_v) & (c.v < 1.0)
    neck_shade = 0.6 + 0.2 * np.clip((c.v - chin) / 0.2, 0, 1)
    c.paint(c.soft(neck, 0.015), t.skin[None, None, :] * neck_shade[..., None])
    shoulders = c.ellipse(0.0, chin + 0.55, 1.1, 0.45) < 1.0
    shade = 0.7 + 0.3 * np.clip(1.0 - np.abs(c.u), 0, 1)
    c.paint(c.soft(shoulders, 0.015), t.clothes[None, None, :] * shade[..., None])


def _draw_face(c: _Canvas, t: FaceTraits) -> np.ndarray:
    """Paint the lit head surface; return the soft face mask."""
    r2 = _face_radius(c, t)
    inside = r2 < 1.0
    nz = np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
    nu = c.u / t.face_half_width * 0.8
    nv = (c.v - t.face_centre_v) / t.face_half_height * 0.8
    norm = np.sqrt(nu**2 + nv**2 + nz**2) + 1e-6
    lambert = np.clip(
        (nu * _LIGHT_DIRECTION[0] + nv * _LIGHT_DIRECTION[1] + nz * _LIGHT_DIRECTION[2]) / norm, 0, 1
    )
    shade = 0.5 + 0.56 * lambert
    mask = c.soft(inside, 0.01)
    c.paint(mask, t.skin[None, None, :] * shade[..., None])
    return mask


def _draw_eyes(c: _Canvas, t: FaceTraits) -> None:
    ev, es = t.eye_height, t.eye_size
    for side in (-1.0, 1.0):
        eu = side * t.eye_spacing
        socket = c.gauss(eu, ev - 0.01, es * 1.6, es * 1.15)
        c.paint(0.7 * socket, t.skin * 0.35)
        white = c.ellipse(eu, ev, es, es * 0.45) < 1.0
        c.paint(c.soft(white, 0.006), 0.5 * np.array([0.9, 0.88, 0.84]) + 0.5 * t.skin * 0.8)
        iris = (c.ellipse(eu, ev, es * 0.55, es * 0.55) < 1.0) & white
        c.paint(c.soft(iris, 0.004), t.iris)
        pupil = (c.ellipse(eu, ev, es * 0.22, es * 0.22) < 1.0) & white
        c.paint(c.soft(pupil, 0.003), np.array([0.03, 0.03, 0.03]))
        glint = c.ellipse(eu - es * 0.15, ev - es * 0.15, es * 0.09, es * 0.09) < 1.0
        c.paint(c.soft(glint, 0.003) * 0.8, np.array([1.0, 1.0, 1.0]))
        lid = (c.ellipse(eu, ev + es * 0.1, es * 1.1, es * 0.62) < 1.0) & (c.v < ev - es * 0.25)
        c.paint(c.soft(lid & ~white, 0.006) * 0.7, t.skin * 0.35)
        lash = np.abs(np.sqrt(c.ellipse(eu, ev, es, es * 0.45)) - 1.0) < 0.18
        c.paint(c.soft(lash & (c.v < ev), 0.004), np.array([0.08, 0.06, 0.05]))
        _draw_brow(c, t, eu, side)


def _draw_brow(c: _Canvas, t: FaceTraits, eu: float, side: float) -> None:
    bv = t.eye_height - t.eye_size * 1.25 - t.brow_thickness * 0.5
    half = t.eye_size * 1.45
    du = (c.u - eu) / half
    centre_v = bv - t.brow_arch * (1.0 - du**2) + side * 0.01 * du
    taper = np.clip(1.0 - 0.5 * np.abs(du + side * 0.3), 0.3, 1.0)
    mask = (np.abs(du) < 1.0) & (np.abs(c.v - centre_v) < t.brow_thickness * 0.5 * taper)
    if t.look == "gargamel":
        mask |= (np.abs(c.u) < t.eye_spacing * 0.4) & (np.abs(c.v - bv + 0.01) < t.brow_thickness * 0.3)
    c.paint(c.soft(mask, 0.008) * 0.9, t.brow)


def _draw_nose(c: _Canvas, t: FaceTraits) -> None:
    top = t.eye_height + 0.02
    tip = top + t.nose_length
    w = t.nose_width
    bridge = c.gauss(0.0, (top + tip) / 2, w * 0.25, t.nose_length * 0.5)
    c.paint(0.25 * bridge, np.clip(t.skin * 1.15, 0, 1))
    side = c.gauss(w * 0.35, (top + tip) / 2 + 0.02, w * 0.22, t.nose_length * 0.45)
    c.paint(0.45 * side, t.skin * 0.5)
    if t.look == "gargamel":
        bulb = c.ellipse(0.0, tip - w * 0.25, w * 0.55, w * 0.45) < 1.0
        bulb_shade = 0.75 + 0.35 * c.gauss(-w * 0.15, tip - w * 0.45, w * 0.3, w * 0.25)
        red = np.array([0.88, 0.55, 0.5])
        c.paint(c.soft(bulb, 0.01), red[None, None, :] * bulb_shade[..., None])
    under = c.gauss(0.0, tip + 0.015, w * 0.55, 0.02)
    c.paint(0.45 * under, t.skin * 0.5)
    for s in (-1.0, 1.0):
        nostril = c.ellipse(s * w * 0.3, tip, w * 0.17, w * 0.09) < 1.0
        c.paint(c.soft(nostril, 0.006) * 0.8, t.skin * 0.3)
    highlight = c.gauss(-w * 0.1, tip - 0.03, w * 0.15, 0.02)
    c.paint(0.3 * highlight, np.array([1.0, 0.97, 0.94]))


def _draw_mouth(c: _Canvas, t: FaceTraits) -> None:
    tip = t.eye_height + 0.02 + t.nose_length
    chin = t.face_centre_v + t.face_half_height
    mv = tip + 0.35 * (chin - tip)
    mw, lt = t.mouth_width, t.lip_thickness
    du = c.u / mw
    curve = 0.02 * du**2
    upper = (np.abs(du) < 1.0) & (c.v < mv + curve) & (c.v > mv - lt * (1 - du**2) + curve)
    lower = (
        (np.abs(du) < 1.0)
        & (c.v >= mv + curve)
        & (c.v < mv + 1.2 * lt * np.sqrt(np.clip(1 - du**2, 0, 1)) + curve)
    )
    c.paint(c.soft(upper, 0.006), t.lip_colour * 0.8)
    lower_shade = (0.85 + 0.25 * c.gauss(0.0, mv + lt * 0.4, mw * 0.5, lt * 0.5))[..., None]
    c.paint(c.soft(lower, 0.006), t.lip_colour[None, None, :] * lower_shade)
    line = (np.abs(du) < 1.05) & (np.abs(c.v - mv - curve) < 0.007)
    c.paint(c.soft(line, 0.004) * 0.8, t.lip_colour * 0.3)
    chin_shadow = c.gauss(0.0, mv + lt * 2.6, mw * 0.6, 0.025)
    c.paint(0.25 * chin_shadow, t.skin * 0.6)


def _draw_front_hair(c: _Canvas, t: FaceTraits, texture: np.ndarray, face_mask: np.ndarray) -> None:
    top = t.face_centre_v - t.face_half_height
    hair_rgb = t.hair[None, None, :] * texture[..., None]
    if t.look == "gargamel":
        fringe = (c.ellipse(0.0, t.eye_height, t.face_half_width * 1.12, 0.34) < 1.0) & (
            np.abs(c.u) > t.face_half_width * 0.78
        )
        c.paint(c.soft(fringe, 0.015), hair_rgb * 0.9)
        stubble = (_face_radius(c, t) < 0.95) & (c.v > t.eye_height + t.nose_length + 0.05)
        c.paint(c.soft(stubble, 0.04) * 0.22 * face_mask, np.array([0.25, 0.22, 0.22]))
        crown = c.gauss(-0.1, top + 0.12, 0.15, 0.08)
        c.paint(0.35 * crown * face_mask, np.array([1.0, 0.98, 0.95]))
        return
    hairline = top + (0.2 if t.hairstyle == "long" else 0.17)
    wave = 0.04 * np.cos(c.u / t.face_half_width * 2.2)
    cap = (c.ellipse(0.0, top + 0.3, t.face_half_width * 1.12, 0.42) < 1.0) & (c.v < hairline + wave)
    c.paint(c.soft(cap, 0.012), hair_rgb)
    if t.hairstyle == "long":
        for s in (-1.0, 1.0):
            inner = t.face_half_width * 0.86
            outer = t.face_half_width * 1.32
            curtain = (s * c.u > inner + 0.08 * np.clip(c.v - t.eye_height, 0, None)) & (s * c.u < outer)
            curtain &= (c.v > hairline - 0.1) & (c.v < 0.98)
            c.paint(c.soft(curtain, 0.012), hair_rgb * 0.9)
    else:
        for s in (-1.0, 1.0):
            side = (s * c.u > t.face_half_width * 0.86) & (s * c.u < t.face_half_width * 1.1)
            side &= (c.v > hairline - 0.1) & (c.v < t.eye_height - 0.06)
            c.paint(c.soft(side, 0.012), hair_rgb * 0.85)


def generate_face(
    seed: int,
    hair_colour: str | None = None,
    hairstyle: str | None = None,
    look: str = "woman",
    size_px: int = 256,
) -> np.ndarray:
    """A square photo-like face picture (size_px x size_px x 3 uint8 RGB), deterministic per arguments."""
    if size_px < 16:
        raise ValueError(f"size_px must be at least 16, got {size_px}")
    t = face_traits(seed, hair_colour, hairstyle, look)
    rng = np.random.default_rng(seed + 7919)
    c = _Canvas(size_px)
    gradient = np.clip((c.v + 1.0) / 2.0, 0, 1)[..., None]
    c.rgb = (t.background_top * (1 - gradient) + t.background_bottom * gradient).astype(np.float32)
    texture = _strands(c, rng)
    _draw_back_hair(c, t, texture)
    _draw_body(c, t)
    face_mask = _draw_face(c, t)
    blush = c.gauss(-0.28, 0.12, 0.09, 0.06) + c.gauss(0.28, 0.12, 0.09, 0.06)
    c.paint(0.12 * blush * face_mask, np.array([0.85, 0.4, 0.4]))
    _draw_eyes(c, t)
    _draw_nose(c, t)
    _draw_mouth(c, t)
    _draw_front_hair(c, t, texture, face_mask)
    rgb = cv2.GaussianBlur(c.rgb, (0, 0), max(size_px / 400.0, 0.4))
    rgb += rng.normal(0.0, 0.012, rgb.shape).astype(np.float32)
    return (np.clip(rgb, 0.0, 1.0) ** (1 / 1.1) * 255.0 + 0.5).astype(np.uint8)


def face_image(person: Person, size_px: int = 256) -> np.ndarray:
    """The picture of `person` (size_px square, RGB uint8): their image file, or generated."""
    if person.face.image is not None:
        bgr = cv2.imread(str(person.face.image), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"cannot read face image {person.face.image} of {person.id!r}")
        bgr = _square_crop(bgr)
        return cv2.cvtColor(
            cv2.resize(bgr, (size_px, size_px), interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2RGB
        )
    spec = dict(person.face.generate or {})
    look = "gargamel" if person.role == "gargamel" else spec.get("look", "woman")
    return generate_face(
        int(spec["seed"]),
        hair_colour=spec.get("hair_colour", person.hair_colour),
        hairstyle=spec.get("hairstyle", person.hairstyle),
        look=look,
        size_px=size_px,
    )


def _square_crop(image: np.ndarray) -> np.ndarray:
    """The centred square part of an image, so a picture is never stretched."""
    h, w = image.shape[:2]
    edge = min(h, w)
    top, left = (h - edge) // 2, (w - edge) // 2
    return image[top : top + edge, left : left + edge]
