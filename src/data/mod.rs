//! Importing measured records. (Being written.)
