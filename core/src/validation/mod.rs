//! Validation on a known path (issue: Table 2 method). (being written)
