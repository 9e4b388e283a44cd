//! rosi_robot
