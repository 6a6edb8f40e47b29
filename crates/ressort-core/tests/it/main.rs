//! Integration tests of the engine core, one module per topic.
