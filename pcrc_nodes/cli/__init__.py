"""The `pcrc` command line."""
