//! Traits and data that `design!` expansions implement (owned by the macro, issue #3).
