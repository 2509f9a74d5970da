"""Shared plumbing of the AUV graph. Pure modules here (no rclpy); the rclpy layer is auv_common.ros."""
