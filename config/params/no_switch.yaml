# Arbiter settings for cells without a three-position enabling switch (hoist, teleoperation):
# after a fail-safe, control returns only after fresh data and a ~/rearm service call.
/**/arbiter:
  ros__parameters:
    require_switch: false
    confidence_budget: 0.5
