//! The staging folder's swap, recovery and checks, each on a case a
//! hostile pass or a review found.

use super::*;
use crate::io::testing::names;
use std::fs::File;

#[test]
fn a_new_set_replaces_the_old_and_keeps_what_is_not_its_own() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("pd.csv"), "old").unwrap();
    std::fs::write(target.join("pd_rigid.csv"), "old").unwrap();
    std::fs::create_dir(target.join("calibrated")).unwrap();
    std::fs::write(target.join("calibrated/keep"), "x").unwrap();
    let owned: Vec<String> = ["pd.csv", "pd_rigid.csv"].map(String::from).to_vec();
    let staged = StagedFolder::create(&target, owned).unwrap();
    std::fs::write(staged.path().join("pd.csv"), "new").unwrap();
    // Until the commit the old set stands.
    assert_eq!(
        std::fs::read_to_string(target.join("pd.csv")).unwrap(),
        "old"
    );
    staged.commit().unwrap();
    assert_eq!(
        std::fs::read_to_string(target.join("pd.csv")).unwrap(),
        "new"
    );
    // The old rigid series is gone (not part of the new set); the
    // calibrated folder stayed.
    assert_eq!(names(&target), vec!["calibrated", "pd.csv"]);
    assert!(target.join("calibrated/keep").exists());
    assert_eq!(names(root.path()), vec!["results"]);
}

#[test]
fn a_dropped_set_leaves_the_old_and_no_trace() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("new");
    {
        let staged = StagedFolder::create(&target, Vec::new()).unwrap();
        std::fs::write(staged.path().join("a"), "x").unwrap();
    }
    assert!(names(root.path()).is_empty());
    // A link as the target is refused.
    std::os::unix::fs::symlink(root.path(), &target).unwrap();
    assert!(matches!(
        StagedFolder::create(&target, Vec::new()),
        Err(OutputError::NotAFolder { .. })
    ));
}

#[test]
fn a_swap_cut_off_by_a_kill_is_finished_by_the_next_command() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("pd.csv"), "new").unwrap();
    // What a kill just after the exchange leaves: the old folder, with
    // a foreign folder not yet moved across, under a dead process's id.
    let stale = root.path().join(".results.4000000000.abcdefgh.reach-new");
    std::fs::create_dir_all(stale.join("calibrated")).unwrap();
    std::fs::write(stale.join("pd.csv"), "old").unwrap();
    std::fs::write(stale.join(SWAPPED_OUT), "").unwrap();
    let owned = vec!["pd.csv".to_string()];
    assert_eq!(recover_stale(&target, &owned.into()), vec![stale.clone()]);
    assert_eq!(names(&target), vec!["calibrated", "pd.csv"]);
    assert_eq!(
        std::fs::read_to_string(target.join("pd.csv")).unwrap(),
        "new"
    );
    assert!(!stale.exists());
}

#[test]
fn a_target_never_claims_the_folders_of_a_longer_name() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    std::fs::create_dir(&target).unwrap();
    // out.5000's staging folder, of a process no one holds any more.
    let other = root.path().join(".out.5000.4000000000.abcdefgh.reach-new");
    std::fs::create_dir_all(other.join("calibrated")).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    assert!(recover_stale(&target, &Owned::default()).is_empty());
    assert!(names(&target).is_empty());
    assert!(other.join("notes.txt").exists());
    drop(StagedFolder::create(&target, Vec::new()).unwrap());
    assert!(other.join("calibrated").is_dir());
}

#[test]
fn recovery_never_moves_a_temporary_into_place() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("pd.csv"), "old").unwrap();
    // A new set a kill cut off before the exchange: marked unswapped,
    // with a partial series under its temporary name.
    let partial = root.path().join(".results.4000000000.abcdefgh.reach-new");
    std::fs::create_dir(&partial).unwrap();
    std::fs::write(partial.join(UNSWAPPED), "").unwrap();
    std::fs::write(
        partial.join(".pd.csv.4000000000.abcdefgh.reach-tmp"),
        "half",
    )
    .unwrap();
    std::fs::write(partial.join("table1.csv"), "new").unwrap();
    // An old folder a kill cut off after the exchange, holding a
    // temporary too.
    let old = root.path().join(".results.4000000001.abcdefgh.reach-new");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join(SWAPPED_OUT), "").unwrap();
    std::fs::write(old.join(".tacit.csv.4000000001.abcdefgh.reach-tmp"), "half").unwrap();
    std::fs::write(old.join("notes.txt"), "user's").unwrap();
    let owned: Owned = vec!["pd.csv".to_string(), "table1.csv".to_string()].into();
    let mut done = recover_stale(&target, &owned);
    done.sort();
    assert_eq!(done, vec![partial, old]);
    assert_eq!(names(&target), vec!["notes.txt", "pd.csv"]);
    assert_eq!(names(root.path()), vec!["results"]);
}

#[test]
fn a_second_writer_of_a_folder_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    let first = StagedFolder::create(&target, Vec::new()).unwrap();
    assert!(matches!(
        StagedFolder::create(&target, Vec::new()),
        Err(OutputError::Busy { .. })
    ));
    std::fs::write(first.path().join("a"), "x").unwrap();
    first.commit().unwrap();
    assert_eq!(names(&target), vec!["a"]);
    assert_eq!(names(root.path()), vec!["results"], "no lock file left");
    drop(StagedFolder::create(&target, Vec::new()).unwrap());
}

#[test]
fn an_owned_name_that_is_not_a_regular_file_is_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    std::fs::create_dir(&target).unwrap();
    std::os::unix::fs::symlink("/etc/passwd", target.join("pd.csv")).unwrap();
    assert!(matches!(
        StagedFolder::create(&target, vec!["pd.csv".to_string()]),
        Err(OutputError::NotRegular { .. })
    ));
    // Not owned: kept as it is.
    assert!(StagedFolder::create(&target, vec!["other".to_string()]).is_ok());
    assert!(matches!(
        StagedFolder::create(Path::new("."), Vec::<String>::new()),
        Err(OutputError::NoFolderName(_))
    ));
}

#[test]
fn a_swap_keeps_another_commands_live_work_inside_the_folder() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    // `reach calibrate --out results/calibrated` at work inside.
    let nested = target.join(".calibrated.4000000000.abcdefgh.reach-new");
    std::fs::create_dir_all(&nested).unwrap();
    let held = File::open(&nested).unwrap();
    assert!(crate::io::cleanup::hold(&held).unwrap());
    let staged = StagedFolder::create(&target, vec!["pd.csv".to_string()]).unwrap();
    std::fs::write(staged.path().join("pd.csv"), "new").unwrap();
    staged.commit().unwrap();
    assert!(
        nested.is_dir(),
        "the live staging folder went with the old folder"
    );
}

#[test]
fn a_folder_made_meanwhile_in_the_new_set_is_merged_not_lost() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("results");
    std::fs::create_dir_all(target.join("sweeps/old")).unwrap();
    std::fs::write(target.join("sweeps/old/precious"), "keep").unwrap();
    std::fs::write(target.join("notes.txt"), "old notes").unwrap();
    let staged = StagedFolder::create(&target, vec!["pd.csv".to_string()]).unwrap();
    std::fs::write(staged.path().join("pd.csv"), "new").unwrap();
    // What `mkdir -p results/sweeps/new` (another command) and a file
    // written meanwhile leave in the new folder right after the
    // exchange.
    std::fs::create_dir_all(staged.path().join("sweeps/new")).unwrap();
    std::fs::write(staged.path().join("notes.txt"), "newer notes").unwrap();
    staged.commit().unwrap();
    assert_eq!(
        std::fs::read_to_string(target.join("sweeps/old/precious")).unwrap(),
        "keep"
    );
    assert!(target.join("sweeps/new").is_dir());
    assert_eq!(
        std::fs::read_to_string(target.join("notes.txt")).unwrap(),
        "newer notes"
    );
    assert_eq!(names(root.path()), vec!["results"]);
}

#[test]
fn an_old_folder_set_aside_with_its_target_gone_is_put_back() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("merged");
    // A kill between the two renames where there is no exchange: the
    // old folder aside (not marked unswapped, but carrying the old
    // folder's mark), the target absent.
    let aside = root.path().join(".merged.4000000000.abcdefgh.reach-new");
    std::fs::create_dir(&aside).unwrap();
    std::fs::write(aside.join(SWAPPED_OUT), "").unwrap();
    std::fs::write(aside.join("notes.txt"), "precious").unwrap();
    assert_eq!(recover_stale(&target, &Owned::default()), vec![aside]);
    assert_eq!(
        std::fs::read_to_string(target.join("notes.txt")).unwrap(),
        "precious"
    );
}

#[test]
fn a_path_ending_in_a_dot_names_no_folder() {
    for p in [".", "..", "out/.", "out/..", "out/./", "./"] {
        assert!(
            matches!(
                StagedFolder::create(Path::new(p), Vec::<String>::new()),
                Err(OutputError::NoFolderName(_))
            ),
            "{p}"
        );
    }
}
