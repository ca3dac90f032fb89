"""Reading configuration files safely and validating them."""
