//! Cross-crate tests of flowmppi live in `tests/tests/`; this library holds their helpers.
