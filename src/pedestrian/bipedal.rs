//! Bipedal pedestrians BM1/BM2 (under construction).
