# the hidden parameters the labels were made with
role_change.c_thresh: 0.78
components.a.penalties[0].zero_at: 0.04
