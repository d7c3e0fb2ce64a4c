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
