//! Drawing charts against any plotters backend. (Being written.)
