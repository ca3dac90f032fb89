"""Reading pcrc's rosbag2 recordings back: driver samples for in-process replay, recorded
decisions for reports, expectations to check."""
