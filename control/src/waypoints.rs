//! The waypoint list of the `waypoints` / `waypoints_file` parameters.
//!
//! Format: `x,y,z;x,y,z;...` in metres, NED (z down). Waypoints are
//! separated by `;` or line breaks; whitespace around numbers, blank entries
//! and a trailing separator are accepted. Errors name the waypoint (counted
//! from 1 among the non-blank entries), the coordinate and the text.

/// Coordinate names with their indefinite article, for messages.
const AXES: [(&str, &str); 3] = [("an", "x"), ("a", "y"), ("a", "z")];

/// Parses a waypoint list (see the module documentation). An empty or blank
/// text gives an empty list; whether that is acceptable is the caller's
/// decision.
pub fn parse_waypoints(text: &str) -> Result<Vec<[f64; 3]>, String> {
    let entries = text
        .split([';', '\n', '\r'])
        .map(str::trim)
        .filter(|e| !e.is_empty());
    let mut points = Vec::new();
    for (i, entry) in entries.enumerate() {
        points.push(parse_point(i + 1, entry)?);
    }
    Ok(points)
}

/// Parses one `x,y,z` entry, the `number`-th of the list.
fn parse_point(number: usize, entry: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = entry.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "waypoint {number}: `{entry}` has {} coordinates, expected 3 (x,y,z)",
            parts.len()
        ));
    }
    let mut point = [0.0; 3];
    for ((slot, text), (article, axis)) in point.iter_mut().zip(&parts).zip(AXES) {
        if text.is_empty() {
            return Err(format!(
                "waypoint {number}: `{entry}` has an empty {axis} coordinate"
            ));
        }
        let value: f64 = text.parse().map_err(|_| {
            format!("waypoint {number}: `{entry}` has {article} {axis} coordinate that is not a number (`{text}`)")
        })?;
        if !value.is_finite() {
            return Err(format!(
                "waypoint {number}: `{entry}` has {article} {axis} coordinate that is not finite (`{text}`)"
            ));
        }
        *slot = value;
    }
    Ok(point)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn separators_whitespace_and_blank_entries() {
        let w = parse_waypoints(" 0,0,1.5 ;10, 0 ,1.5;\n\n 10,2,1.5\r\n;; -1e1,2.5,0;").unwrap();
        assert_eq!(
            w,
            vec![
                [0.0, 0.0, 1.5],
                [10.0, 0.0, 1.5],
                [10.0, 2.0, 1.5],
                [-10.0, 2.5, 0.0]
            ]
        );
        assert_eq!(parse_waypoints("").unwrap(), Vec::<[f64; 3]>::new());
        assert_eq!(parse_waypoints(" ;\n ; ").unwrap(), Vec::<[f64; 3]>::new());
    }

    #[test]
    fn errors_name_the_waypoint_the_coordinate_and_the_text() {
        let cases = [
            (
                "0,0,0;1,1,1;1.5,abc,2",
                "waypoint 3: `1.5,abc,2` has a y coordinate that is not a number (`abc`)",
            ),
            (
                "0,0,0;\n;1,2",
                "waypoint 2: `1,2` has 2 coordinates, expected 3 (x,y,z)",
            ),
            (
                "1,2,3,4",
                "waypoint 1: `1,2,3,4` has 4 coordinates, expected 3 (x,y,z)",
            ),
            ("0,,1", "waypoint 1: `0,,1` has an empty y coordinate"),
            (
                "0,0,0;inf,0,0",
                "waypoint 2: `inf,0,0` has an x coordinate that is not finite (`inf`)",
            ),
            (
                "1,2,NaN",
                "waypoint 1: `1,2,NaN` has a z coordinate that is not finite (`NaN`)",
            ),
            (
                "1,2,1e999",
                "waypoint 1: `1,2,1e999` has a z coordinate that is not finite (`1e999`)",
            ),
        ];
        for (text, want) in cases {
            assert_eq!(parse_waypoints(text).unwrap_err(), want, "for {text:?}");
        }
    }
}
