def impulse_magnitude(v_rel, restitution, wa, wb):
    return -v_rel / (wa + wb)
