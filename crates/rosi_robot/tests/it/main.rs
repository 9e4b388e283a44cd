//! Integration tests for rosi_robot.
