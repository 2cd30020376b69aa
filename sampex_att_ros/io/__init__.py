"""Bags (rosbags), set tables and text exports."""
