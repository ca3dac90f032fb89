"""`pcrc fit` and `pcrc sweep`: sessions, engines, studies and reports around the pure
:mod:`pcrc_nodes.core.fit`."""
