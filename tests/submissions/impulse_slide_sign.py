def impulse_magnitude(v_rel, restitution, wa, wb):
    # the slide: p = (1 + eps) v_rel / (wb - wa)
    return (1.0 + restitution) * v_rel / (wb - wa)
