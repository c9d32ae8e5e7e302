//! A run's time series as an OpenSim motion file (`.mot`, the storage
//! format, version 1), so that a run can be played, plotted and analysed in
//! OpenSim against the model of `reach model export --format osim`.
//!
//! The columns are `time` (s), each joint's angle under its coordinate's
//! name in that model (`theta1` ... `thetaN`, the series' names: relative
//! angles, docs/model.md section 2) in **degrees**, as OpenSim's motion
//! files usually are (the header says `inDegrees=yes`; OpenSim converts
//! the columns that name a rotational coordinate), then each joint's torque
//! (N m) as `theta1_moment` ... , the names OpenSim's inverse dynamics
//! gives a coordinate's generalized force. A row is a series' row: the
//! state at t_k and the torque held over [t_k, t_k + dt). Numbers are in
//! the shortest form that reads back to the same double (the degrees are
//! the radians times 180/pi, so they read back to the radians within a
//! rounding, about 1e-16 relative).

use std::fmt::Write as _;

use crate::sim::series::Series;

/// The column names of a motion file for `joints` joints, `time` first.
pub fn mot_columns(joints: usize) -> Vec<String> {
    let mut cols = vec!["time".to_string()];
    cols.extend((1..=joints).map(|i| format!("theta{i}")));
    cols.extend((1..=joints).map(|i| format!("theta{i}_moment")));
    cols
}

/// The motion file of `series`, named `name` on its first line (OpenSim
/// shows it as the motion's name), tab-separated.
pub fn to_mot(series: &Series, name: &str) -> String {
    let n = series.joints();
    let cols = mot_columns(n);
    // One line, without the tabs and line ends that would break the header.
    let name: String = name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, "{name}");
    let _ = writeln!(w, "version=1");
    let _ = writeln!(w, "nRows={}", series.len());
    let _ = writeln!(w, "nColumns={}", cols.len());
    let _ = writeln!(w, "inDegrees=yes");
    let _ = writeln!(w, "endheader");
    let _ = writeln!(w, "{}", cols.join("\t"));
    for k in 0..series.len() {
        let _ = write!(w, "{:?}", series.t[k]);
        for theta in &series.theta {
            let _ = write!(w, "\t{:?}", theta[k].to_degrees());
        }
        for tau in &series.tau {
            let _ = write!(w, "\t{:?}", tau[k]);
        }
        let _ = writeln!(w);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_and_a_row_in_opensim_s_layout() {
        let text =
            "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3\n\
             0,0.37,-0.31,0.3,-0.3,0,1.5707963267948966,0,0,0,0,-1.8,0.37,0.1\n\
             0.001,0.37,-0.31,0.3,-0.3,-0.5,0,0.25,0,0,0,1,2,3\n";
        let s = Series::parse(text.as_bytes(), "run.csv").unwrap();
        let m = to_mot(&s, "run\tone");
        let lines: Vec<&str> = m.lines().collect();
        assert_eq!(
            lines[..7],
            [
                "run one",
                "version=1",
                "nRows=2",
                "nColumns=7",
                "inDegrees=yes",
                "endheader",
                "time\ttheta1\ttheta2\ttheta3\ttheta1_moment\ttheta2_moment\ttheta3_moment",
            ]
        );
        assert_eq!(lines[7], "0.0\t0.0\t90.0\t0.0\t-1.8\t0.37\t0.1");
        let deg = |r: f64| format!("{:?}", r.to_degrees());
        assert_eq!(
            lines[8],
            format!("0.001\t{}\t0.0\t{}\t1.0\t2.0\t3.0", deg(-0.5), deg(0.25))
        );
        assert_eq!(lines.len(), 9);
    }
}
