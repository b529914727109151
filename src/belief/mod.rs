//! The belief over object poses.
