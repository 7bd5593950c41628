//! Fixtures shared by the CLI's integration tests.

/// A small SI scenario: a 100 kg lead and a 5 kg drogue on 100 m of line,
/// 10 beads, released at 1000 m and 50 m/s; the line is fully out well
/// before 10 s and nothing reaches the ground.
#[allow(dead_code)] // not every test binary that includes `common` uses it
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

/// A CSV file as named columns of text (the space-output tests read
/// timeseries.csv and contacts.csv with it).
#[allow(dead_code)] // not every test binary that includes `common` reads CSV
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

#[allow(dead_code)]
impl Table {
    pub fn read(path: &std::path::Path) -> Table {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows = r
            .records()
            .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
            .collect();
        Table { header, rows }
    }
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }
    pub fn f64s(&self, name: &str) -> Vec<f64> {
        let i = self.col(name);
        self.rows.iter().map(|r| r[i].parse().unwrap()).collect()
    }
    pub fn usizes(&self, name: &str) -> Vec<usize> {
        let i = self.col(name);
        self.rows.iter().map(|r| r[i].parse().unwrap()).collect()
    }
    pub fn strs(&self, name: &str) -> Vec<String> {
        let i = self.col(name);
        self.rows.iter().map(|r| r[i].clone()).collect()
    }
}
