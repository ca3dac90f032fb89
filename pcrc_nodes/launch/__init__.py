"""`pcrc up`: cell descriptions and the process supervisor that runs them."""
