//! Linear pedestrians: moving force and SMD (under construction).
