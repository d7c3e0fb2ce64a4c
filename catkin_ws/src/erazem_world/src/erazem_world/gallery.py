"""The face gallery: what the robot may know about people beforehand (docs/contract.md).

Each person's id, role, face picture and hair attributes, as the course gave its
students the faces to train on. Positions, favourite colours, likes and
will_marry are deliberately left out: the robot has to find those out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from erazem_world.faces import face_image
from erazem_world.world import World


@dataclass(frozen=True)
class GalleryEntry:
    """One person as the recogniser trains on them; `image` is RGB uint8."""

    id: str
    role: str
    image: np.ndarray
    hair_colour: str | None
    hairstyle: str | None


def face_gallery(world: World, size_px: int = 256) -> list[GalleryEntry]:
    """The gallery of every person in `world`, in the world file's order."""
    return [
        GalleryEntry(
            id=person.id,
            role=person.role,
            image=face_image(person, size_px),
            hair_colour=person.hair_colour,
            hairstyle=person.hairstyle,
        )
        for person in world.people
    ]


def gallery_attributes(world_name_or_path) -> list[tuple[str, str, str | None, str | None]]:
    """(id, role, hair colour, hairstyle) of every gallery person, without pictures or anything
    the robot must find out itself (where people are, colours, likes, will_marry)."""
    from erazem_world.loader import load_world

    return [(p.id, p.role, p.hair_colour, p.hairstyle) for p in load_world(world_name_or_path).people]
