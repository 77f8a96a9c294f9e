//! Accuracy bars (in progress).
