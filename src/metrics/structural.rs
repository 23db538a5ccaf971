//! Structural response metrics (under construction).
