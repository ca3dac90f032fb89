"""The pure core of pcrc: algorithms with no ROS dependency, unit-tested without DDS."""
