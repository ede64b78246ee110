//! The parameter table in firmware/README.md stays in step with the code's table.

use homeward_firmware::params::DEFS;

#[test]
fn readme_lists_every_parameter_with_its_default_and_unit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&path).expect("firmware/README.md");
    for d in DEFS {
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", d.name)))
            .unwrap_or_else(|| panic!("README has no row for {}", d.name));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let default: f32 = cells[2].parse().expect("numeric default");
        assert_eq!(default, d.default, "{}: README default", d.name);
        assert_eq!(cells[5], d.unit, "{}: README unit", d.name);
    }
}
