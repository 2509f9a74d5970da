"""The rclpy layer of auv_common: QoS, message <-> core conversions, diagnostics, the lockstep port,
parameter declaration from the spec tables, the node entry point and the bag recorder."""
