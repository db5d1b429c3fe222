"""The roster example of docs/INSTRUCTORS.md, as written: the students' folder need not exist."""

from course_kin.cli.main import main


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_the_instructors_roster_example_makes_its_students_folder(tmp_path, capsys, monkeypatch):
    """docs/INSTRUCTORS.md runs `roster ... --students-dir submissions` in a fresh folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "names.txt").write_text("Ada\nBo\n")
    (tmp_path / "secret.txt").write_text("0123456789abcdef0123456789abcdef\n")
    status, out, err = _run(capsys, "roster", "names.txt", "--secret-file", "secret.txt",
                            "-o", "roster.csv", "--students-dir", "submissions")
    assert status == 0, err
    assert sorted(p.parent.name for p in (tmp_path / "submissions").glob("*/student.toml")) \
        == ["Ada", "Bo"]
    (tmp_path / "afile").write_text("x")
    status, _, err = _run(capsys, "roster", "names.txt", "--secret-file", "secret.txt",
                          "-o", "r2.csv", "--students-dir", "afile")
    assert status == 2 and "the file" in err and len(err.splitlines()) == 1
