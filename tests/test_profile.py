"""validation.profile: the contact step's time by stage of its column, read from the profiler's caller table."""

from validation import piles, profile


def test_the_profile_counts_each_stage_once_per_sub_step_of_the_column():
    # a tower of 3 cubes standing still for 5 steps: no impact, no stop, so every step is one sub-step and each
    # stage of the column runs once in it; the counts come from the profiler's caller table, not from the code
    rows = {r["label"]: r for r in profile.profile(piles.tower(3, duration=0.05), "symplectic_euler")}
    column = rows["the column (world.advance), profiled"]
    assert column["calls"] == 5
    for label, _, _ in profile.STAGES:
        expected = 0 if label == "stops inside the step" else 5
        assert rows[label]["calls"] == expected, label
        assert 0.0 <= rows[label]["seconds"] <= column["seconds"]
    # the stages are called from the column, so together they cannot take longer than it
    assert sum(rows[label]["seconds"] for label, _, _ in profile.STAGES) <= column["seconds"]
    # a tower resting without friction slip: Coulomb's law is solved (the resting forces), Gauss-Seidel never
    assert rows["Coulomb's law, active set (solve_coulomb)"]["calls"] >= 5
    assert rows["  projected Gauss-Seidel fallback"]["calls"] == 0
    text = profile.format_profile(list(rows.values()), "tower-3")
    assert text.startswith("tower-3") and "first event (time of impact, rocking)" in text
