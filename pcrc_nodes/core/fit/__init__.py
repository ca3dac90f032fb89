"""Fitting the confidence model to labelled sessions: the ROS-free parts (the vectorised model
chain over cached signals, labels, the objective, the search space)."""
