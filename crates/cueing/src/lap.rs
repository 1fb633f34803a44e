//! The built-in 6-DoF lap (being written).
