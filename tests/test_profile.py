"""validation.profile: the contact step's time by stage of its column, read from the profiler's caller table."""

from validation import piles, profile


def test_the_profile_counts_each_stage_once_per_sub_step_of_the_column():
    # a tower of 3 cubes standing still for 5 steps: no impact, no stop, so every step is one sub-step and each
    # stage of the column runs once in it; the counts come from the profiler's caller table, not from the code
    rows = {r["label"]: r for r in profile.profile(piles.tower(3, duration=0.05), "symplectic_euler")}
    column = rows["the column (world.advance), profiled"]
    assert column["calls"] == 5
    for label, _ in profile.stages():
        assert rows[label]["calls"] == 5, label
        assert 0.0 <= rows[label]["seconds"] <= column["seconds"]
    # the stages are called from the column, so together they cannot take longer than it
    assert sum(rows[label]["seconds"] for label, _ in profile.stages()) <= column["seconds"]
    # a tower resting without friction slip: Coulomb's law is solved (the resting forces), Gauss-Seidel never
    assert rows["Coulomb's law, active set (solve_coulomb)"]["calls"] >= 5
    assert rows["  projected Gauss-Seidel fallback"]["calls"] == 0
    text = profile.format_profile(list(rows.values()), "tower-3")
    assert text.startswith("tower-3") and "time of impact (step 1)" in text


def test_a_stage_counts_only_its_calls_from_the_column_not_those_of_the_time_of_impact():
    # a ball 2 mm over the ground: the time of impact probes the motion along the way (first_contact's d(τ)),
    # but the column itself moves the bodies at most once per step plus once per sub-step it cuts (each pass of
    # its loop, after the broad phase): a profile that counted every caller would count the probes too
    from reference.scene import scene_from_dict

    scene = scene_from_dict({
        "name": "drop", "duration": 0.05, "dt": 1e-3, "effects": ["gravity", "contact"], "gravity": [0, 0, -9.81],
        "contact": {"restitution": 0.5},
        "bodies": [{"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0, "position": [0, 0, 0.102]},
                   {"name": "ground", "shape": "plane", "position": [0, 0, 0], "normal": [0, 0, 1]}]})
    rows = {r["label"]: r for r in profile.profile(scene, "symplectic_euler")}
    column, broad = rows["the column (world.advance), profiled"]["calls"], rows["broad phase"]["calls"]
    probes = rows["narrow phase: distance"]["calls"] - rows["time of impact per pair (first_contact)"]["calls"]
    motion = rows["integrate"]["calls"]
    assert probes > column + broad - motion  # the probes alone would break the bound below if counted
    assert column <= motion <= column + broad
