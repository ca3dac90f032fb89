"""Safety rules: the authority gate, enabling switch, and input health counters."""
