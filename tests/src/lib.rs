//! Support crate for the integration-test binary `integration` (see `integration/`).
