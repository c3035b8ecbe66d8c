"""validation.fingerprint: the record of the built-in scenes that a "no change of physics" is checked with."""

import numpy as np

from validation import fingerprint


def test_the_same_code_gives_identical_fingerprints_and_a_change_is_found(tmp_path):
    before, after = tmp_path / "before.npz", tmp_path / "after.npz"
    fingerprint.write(before, names=["ball-drop", "box-resting"], seconds=0.05, progress=lambda _: None)
    fingerprint.write(after, names=["ball-drop", "box-resting"], seconds=0.05, progress=lambda _: None)
    assert [(s, v) for s, v, _ in fingerprint.compare(before, after)] == [("ball-drop", "identical"),
                                                                         ("box-resting", "identical")]
    arrays = dict(np.load(after))
    arrays["ball-drop/x"] = arrays["ball-drop/x"] + 1e-13  # a change of round-off in one scene
    np.savez(after, **arrays)
    rows = {s: (v, d) for s, v, d in fingerprint.compare(before, after)}
    assert rows["box-resting"][0] == "identical" and rows["ball-drop"][0] == "differs"
    assert 0.9e-13 < rows["ball-drop"][1]["x"] < 1.1e-13
    assert fingerprint.compare(before, after, tolerance=1e-12)[0][1] == "within"
    assert fingerprint.main(["compare", str(before), str(after)]) == 1
