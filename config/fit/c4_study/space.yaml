# Search space of the generated C4 study (docs/guides/fit.md): the threshold and one boundary.
parameters:
  role_change.c_thresh: {low: 0.55, high: 0.92}
  components.a.penalties[0].zero_at: {low: 0.02, high: 0.08}
