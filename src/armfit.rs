//! armfit placeholder
