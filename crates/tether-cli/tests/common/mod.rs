//! Fixtures shared by the CLI's integration tests.

/// A small SI scenario: a 100 kg lead and a 5 kg drogue on 100 m of line,
/// 10 beads, released at 1000 m and 50 m/s; the line is fully out well
/// before 10 s and nothing reaches the ground.
pub const SMALL_SCENARIO: &str = r#"
units = "si"

[simulation]
end_time = 10
output_rate = 1000

[release]
altitude = 1000
velocity = [50, 0, 0]

[lead]
mass = 100
area = 0.05

[follower]
mass = 5
area = 0.05
drag_ratio = 3

[tether]
length = 100
linear_density = 0.01
diameter = 0.003
stiffness = 5e4
beads = 10

[reel]
radius = 0.05
mass = 1
"#;
