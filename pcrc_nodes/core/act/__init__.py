"""Acting on the decision: the command mux and the Jexo assist rules."""
