"""Acting on the decision: the command mux and its blend and scale modes."""
