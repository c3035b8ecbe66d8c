def time_of_impact(d, t0, t1, tol):
    a, b = t0, t1
    while b - a > tol:
        m = 0.5 * (a + b)
        if d(m) <= 0.0:
            b = m
        else:
            a = m
    return b  # the end at which the bodies already overlap
