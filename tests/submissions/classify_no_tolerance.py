def classify(v_rel, tol):
    if v_rel > 0:
        return "separating"
    if v_rel < 0:
        return "colliding"
    return "resting"
