//! run (under construction).
