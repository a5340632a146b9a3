"""Tests of panto_ros.bag, the recorder node and panto bag (mirrors the package)."""
