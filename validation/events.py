"""Which simultaneous impact, and which round of it, each contact event of a run belongs to.

    labels = impact_rounds(traj.events)    # per event: (impact number, round) or (None, None)

The reference resolves all the contacts touching at one instant together (``reference.collision.world``,
``_respond``), and records them in this order:

1. if a contact approaches faster than the resting speed v_rest, the impact with restitution ε, in rounds
   (``reference.collision.response.rounds``): round 1 takes the contacts approaching faster than v_rest
   (classified "colliding"); each later round adds the contacts that the impulses so far left approaching
   and solves again over all contacts taken, until none approaches. Every contact that received an impulse,
   or was colliding, is one event; its Δp is summed over its rounds, v_rel⁻ is its speed at the instant and
   v_rel⁺ after the last round;
2. then, if a contact still approaches (slower than v_rest), a plastic landing (ε = 0, in rounds of its own):
   one "resting" event per new landing, v_rel⁻ what the impact with ε left. From then on resting forces
   hold it.

So the rows of one instant are one simultaneous impact, and a row that puzzles alone is a round of it: a
"resting" or "separating" row whose v_rel⁻ does not approach and yet has Δp > 0 was pushed into approaching
by the others' impulses and taken by a later round; a "colliding" row with v_rel⁺ < 0 was still approaching
after the rounds with ε, and its landing row follows. The events do not carry the round that took a
contact, so ``impact_rounds`` reads it from the order above: "1" (colliding: round 1), "later" (not
approaching faster than v_rest at the instant yet Δp > 0: a later round took it, or the landing stopped its
slow approach) and "landing" (the plastic pass: every row of an instant without a colliding one, and from
the first row that repeats a contact already listed at the instant on).
"""

from __future__ import annotations

__all__ = ["impact_rounds", "FIRST_ROUND", "LATER_ROUND", "LANDING", "ROUNDS_EXPLAINED"]

IMPACT_CLASSES = ("colliding", "resting", "separating")  # a "stick" event (friction: a slide stopped) is no impact
FIRST_ROUND, LATER_ROUND, LANDING = "1", "later", "landing"

# The events table's note on its "impact" and "round" columns (``rigid simulate --events``).
ROUNDS_EXPLAINED = (
    "impact: the rows at one instant, resolved together as one simultaneous impact. round: an impact is solved "
    "in rounds — round 1 takes the contacts approaching faster than the resting speed (class colliding), each "
    "later round adds those the impulses so far left approaching and solves again over all taken, until none "
    "approaches; Δp is a contact's total over its rounds, v_rel⁻ its speed at the instant, v_rel⁺ after the "
    "last round. 1: taken in round 1. later: did not approach at the instant (resting or separating), yet got "
    "Δp: the others' impulses pushed it into approaching and a later round took it (or the landing stopped "
    "its slow approach). landing: still approaching slower than the resting speed after the rounds with ε "
    "(a colliding row with v_rel⁺ < 0 is followed by its landing), stopped plastically (ε = 0), then held by "
    "resting forces."
)


def impact_rounds(events):
    """Per event, (impact, round): impact numbers the instants with impact events 1, 2, …; round is
    FIRST_ROUND, LATER_ROUND or LANDING (module docstring). (None, None) for an event that is no impact
    (class "stick")."""
    labels = [(None, None)] * len(events)
    number, k = 0, 0
    while k < len(events):
        if events[k].classification not in IMPACT_CLASSES:
            k += 1
            continue
        end = k
        while end < len(events) and events[end].time == events[k].time and \
                events[end].classification in IMPACT_CLASSES:
            end += 1
        number += 1
        rows = range(k, end)
        landing = not any(events[i].classification == "colliding" for i in rows)  # no impact with ε ran
        listed = set()
        for i in rows:
            e = events[i]
            contact = (e.bodies, e.kind, e.point)
            landing = landing or contact in listed  # a contact listed again: the landing pass has begun
            listed.add(contact)
            labels[i] = (number, LANDING if landing else FIRST_ROUND if e.classification == "colliding"
                         else LATER_ROUND)
        k = end
    return labels
