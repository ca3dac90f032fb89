"""`pcrc report`: the figures an integrator wants from a recording, as PNG and one HTML page."""
