//! study (under construction).
