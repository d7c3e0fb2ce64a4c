"""What the brain knows: trusted objects, the gallery, and what people have said.

Objects come from the robustifiers (`/face_detections`, `/ring_detections`,
`/cylinder_detections`): each trusted object is re-sent on every update, so
the newest message of an id replaces the older one. Faces seen but not yet
trusted (`/face_candidates`) are kept apart as glimpses. The gallery is the world's
face gallery (each person's id, role and hair), which the course gave its
students beforehand; everything else (where people are, favourite colours,
who likes or marries whom) the robot learns on the way. Memory is plain data
so it can be saved to JSON and a restarted brain resumes from it.
"""

from __future__ import annotations

import math
import threading
from dataclasses import asdict, dataclass, field
from typing import Any

Pose2D = tuple[float, float, float]


@dataclass
class TrustedObject:
    """One robustified object: where it is and where to stand to approach it (map frame)."""

    id: str
    type: str  # face | ring | cylinder
    x: float
    y: float
    z: float
    approach: Pose2D
    colour: str = ""
    label: str = ""
    count: int = 1
    image: Any = field(default=None, repr=False, compare=False)  # the node's picture (face crop)

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True)
class GalleryPerson:
    """A person of the face gallery: who they are, not where."""

    id: str
    role: str  # gargamel | woman
    hair_colour: str | None = None
    hairstyle: str | None = None


class Memory:
    """Thread-safe store of trusted objects and of what the mission has learnt."""

    def __init__(self, gallery: list[GalleryPerson]):
        self.gallery = {person.id: person for person in gallery}
        self._objects: dict[str, TrustedObject] = {}
        # ids dropped as wrong: a re-send still in flight must not restore one
        self._forgotten: set[str] = set()
        self._glimpses: dict[str, tuple[float, TrustedObject]] = {}  # id -> (heard at, candidate)
        self._lock = threading.Lock()
        self.preferences: tuple[str, str] | None = None  # (hair_colour, hairstyle) Gargamel likes
        self.favourite_colours: dict[str, str] = {}
        self.excluded_women: dict[str, str] = {}  # woman id -> why she is never chosen again
        self.coin_tossed_for: str | None = None  # colour of the well that got the coin
        self.held_ring: str | None = None  # colour of the ring in the arm

    # ---- objects -------------------------------------------------------------
    def update(self, obj: TrustedObject) -> bool:
        """Store a trusted object; True when its id is new. A forgotten id is ignored."""
        with self._lock:
            if obj.id in self._forgotten:
                return False
            new = obj.id not in self._objects
            self._objects[obj.id] = obj
            return new

    def forget(self, object_id: str) -> None:
        """Drop an object that is not where it was trusted, or whose estimate is off, for good.

        Its robustifier forgets it too (`~forget`) and trusts fresh detections under a new id;
        a re-send of the old id published before that (seen in CI: 13 ms after the brain
        forgot a cramped ring estimate, which then looked found again) is ignored."""
        with self._lock:
            self._objects.pop(object_id, None)
            self._forgotten.add(object_id)

    def allow_again(self, object_id: str) -> None:
        """Take re-sends of a forgotten id again (its robustifier could not be told to forget it)."""
        with self._lock:
            self._forgotten.discard(object_id)

    def objects(self, object_type: str | None = None) -> list[TrustedObject]:
        with self._lock:
            return [o for o in self._objects.values() if object_type is None or o.type == object_type]

    def glimpse(self, obj: TrustedObject, heard_at: float) -> None:
        """Store an object a robustifier has seen but not yet trusted (re-sent while it stays so)."""
        with self._lock:
            self._glimpses[obj.id] = (heard_at, obj)

    def glimpses(self, object_type: str, now: float, max_age_s: float) -> list[TrustedObject]:
        """Untrusted objects of a type heard of within `max_age_s`: older ones were trusted,
        merged or dropped since. Not saved: the robustifier re-sends them to a restarted brain."""
        with self._lock:
            return [
                obj
                for heard_at, obj in self._glimpses.values()
                if obj.type == object_type and now - heard_at <= max_age_s
            ]

    def person(self, person_id: str) -> TrustedObject | None:
        """The trusted face of a person (the best-supported one if several carry the label)."""
        faces = [o for o in self.objects("face") if o.label == person_id]
        return max(faces, key=lambda o: o.count) if faces else None

    def gargamel_id(self) -> str | None:
        return next((p.id for p in self.gallery.values() if p.role == "gargamel"), None)

    def gargamel(self) -> TrustedObject | None:
        gid = self.gargamel_id()
        return self.person(gid) if gid else None

    def of_colour(self, object_type: str, colour: str) -> TrustedObject | None:
        """The best-supported trusted ring or cylinder of a colour."""
        found = [o for o in self.objects(object_type) if o.colour == colour]
        return max(found, key=lambda o: o.count) if found else None

    # ---- women ---------------------------------------------------------------
    def matches(self, person_id: str) -> bool:
        """A woman of the gallery whose hair is what Gargamel asked for."""
        person = self.gallery.get(person_id)
        if person is None or person.role != "woman" or self.preferences is None:
            return False
        return (person.hair_colour, person.hairstyle) == self.preferences

    def candidate_women(self) -> list[str]:
        """Gallery women who match and were not excluded (seen or not)."""
        return [pid for pid in self.gallery if self.matches(pid) and pid not in self.excluded_women]

    def nearest_known_candidate(self, robot_xy: tuple[float, float]) -> TrustedObject | None:
        """The trusted face of a candidate woman nearest to the robot."""
        faces = [self.person(pid) for pid in self.candidate_women()]
        faces = [f for f in faces if f is not None]
        if not faces:
            return None
        return min(faces, key=lambda f: math.hypot(f.approach[0] - robot_xy[0], f.approach[1] - robot_xy[1]))

    def exclude(self, person_id: str, reason: str) -> None:
        self.excluded_women[person_id] = reason

    # ---- persistence -----------------------------------------------------------
    def to_dict(self) -> dict:
        """Everything except pictures, as JSON-ready data (summary, resume after restart)."""
        objects = []
        for obj in self.objects():
            data = asdict(obj)
            data.pop("image")
            data["approach"] = list(obj.approach)
            objects.append(data)
        return {
            "objects": objects,
            "preferences": list(self.preferences) if self.preferences else None,
            "favourite_colours": dict(self.favourite_colours),
            "excluded_women": dict(self.excluded_women),
            "coin_tossed_for": self.coin_tossed_for,
            "held_ring": self.held_ring,
            "forgotten": sorted(self._forgotten),
        }

    def restore(self, data: dict) -> None:
        """Take back what `to_dict` saved (objects keep their pictures if re-sent later)."""
        with self._lock:
            self._forgotten.update(data.get("forgotten", []))
        for item in data.get("objects", []):
            item = dict(item)
            item["approach"] = tuple(item["approach"])
            self.update(TrustedObject(**item))
        prefs = data.get("preferences")
        self.preferences = (prefs[0], prefs[1]) if prefs else None
        self.favourite_colours.update(data.get("favourite_colours", {}))
        self.excluded_women.update(data.get("excluded_women", {}))
        self.coin_tossed_for = data.get("coin_tossed_for")
        self.held_ring = data.get("held_ring")
