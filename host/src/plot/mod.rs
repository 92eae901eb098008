//! Plots as SVG, written by hand (PNG by rasterising the SVG): the scale's
//! curves like Figs. 40-42 of the notes, and the deformed rod to scale.

pub mod curves;
pub mod png;
pub mod shape;
pub mod svg;
