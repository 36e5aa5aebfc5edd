//! Simulator: walking subjects, sensor errors, ground truth. (being written)
