"""Does the simulator bear out a mission the brain ended DONE? (benchmarks only: reads the world file).

The brain cannot sense a coin in a well or a ring in its gripper; it ends DONE when the
woman it brought a ring to says yes. The simulator's /sim/events know what happened: a
coin fell into a well (`coin_tossed`), the arm picked a ring off its wall (`ring_picked`)
and held it out to the woman the robot faced (`ring_delivered`, the offer_ring pose). A DONE is borne out when
a woman who will marry and whom Gargamel likes got the ring of her favourite colour, and a
coin went into the well of that colour.
"""

from __future__ import annotations

from collections.abc import Iterable


def simulator_verdict(world, events: Iterable[dict]) -> str:
    """'' when the events bear out a DONE mission in `world` (erazem_world.World), else what is missing."""
    events = list(events)
    tossed = {e.get("colour") for e in events if e.get("event") == "coin_tossed"}
    delivered = {(e.get("woman"), e.get("colour")) for e in events if e.get("event") == "ring_delivered"}
    liked = set(world.gargamel.likes)
    brides = [w for w in world.women if w.will_marry and w.id in liked]
    if not brides:
        return "the world has no woman Gargamel likes who will marry"
    for bride in brides:
        if bride.favourite_colour in tossed and (bride.id, bride.favourite_colour) in delivered:
            return ""
    wanted = ", ".join(f"{b.id} ({b.favourite_colour})" for b in brides)
    return (
        f"no bride ({wanted}) got the ring of her colour with a coin in that well: coins {sorted(tossed)}, "
        f"rings delivered {sorted(delivered)}"
    )


def misheard_answers(world, memory: dict | None, events: Iterable[dict]) -> list[str]:
    """What the brain acted on that the people did not say, from its memory at the end
    (summary.json's `memory`) and the simulator's events, against `world`.

    A misheard answer that was caught (asked again, confirmed) leaves nothing in the memory, so
    this counts only answers the robot acted on: Gargamel's preferences, a woman's favourite
    colour, a woman dropped as disliked or as refusing, and a ring handed to a woman Gargamel
    does not like (his yes was misheard)."""
    memory = memory or {}
    found: list[str] = []
    gargamel = world.gargamel
    said = gargamel.preferences or {}
    heard = memory.get("preferences")
    if heard and tuple(heard) != (said.get("hair_colour"), said.get("hairstyle")):
        found.append(
            f"Gargamel's preferences taken as {' '.join(heard)}; he likes"
            f" {said.get('hair_colour')} {said.get('hairstyle')}"
        )
    women = {w.id: w for w in world.women}
    for woman_id, colour in (memory.get("favourite_colours") or {}).items():
        truth = women[woman_id].favourite_colour if woman_id in women else None
        if colour != truth:
            found.append(f"{woman_id}'s favourite colour taken as {colour}; she likes {truth}")
    for woman_id, reason in (memory.get("excluded_women") or {}).items():
        woman = women.get(woman_id)
        if woman is None:
            continue
        if "does not like her" in reason and woman_id in gargamel.likes:
            found.append(f"{woman_id} dropped as disliked; Gargamel likes her")
        if "will not marry" in reason and woman.will_marry:
            found.append(f"{woman_id} dropped as refusing; she will marry")
    for event in events:
        if event.get("event") == "ring_delivered" and event.get("woman") not in gargamel.likes:
            found.append(f"a ring handed to {event.get('woman')}, whom Gargamel does not like")
    return found
