//! The FMI 3.0 C layer driven through raw pointers with a small test model (see
//! `tests/python/test_fmi3*.py` for the same through fmpy on the real FMUs).

#![allow(clippy::unwrap_used, clippy::panic)]
