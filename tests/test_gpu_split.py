"""tools/gpu_split.sh: gpu-stage's two halves cut into N parts and joined again by the last part's join.sh,
as the N device calls do, give back the archive's files; a missing or damaged part, or a bad N, is refused
with a one-line reason and its own exit code."""

import io
import os
import shutil
import subprocess
import tarfile

import pytest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "tools", "gpu_split.sh")


def _checkout(tmp_path):
  """A git checkout holding gpu-stage's output for an archive of site/warp/kernel.txt (random bytes, so
  xz cannot shrink it below the size the parts are cut at)."""
  repo = tmp_path / "repo"
  repo.mkdir()
  subprocess.run(["git", "init", "-q", str(repo)], check=True)
  payload = os.urandom(50_000)
  buf = io.BytesIO()
  with tarfile.open(fileobj=buf, mode="w:xz") as tar:
    info = tarfile.TarInfo("site/warp/kernel.txt")
    info.size = len(payload)
    tar.addfile(info, io.BytesIO(payload))
  archive = buf.getvalue()
  half = (len(archive) + 1) // 2
  for folder, name, part in ((".gpu-a", "part-aa", archive[:half]), (".gpu-b", "part-ab", archive[half:])):
    (repo / folder).mkdir()
    (repo / folder / name).write_bytes(part)
  return repo, payload


def _split(repo, *args):
  return subprocess.run(["bash", SCRIPT, *args], cwd=repo, capture_output=True, text=True)


def _join(repo, n, stage, dest):
  env = os.environ | {"GPU_STAGE_TMP": str(stage), "GPU_SITE_PARENT": str(dest)}
  return subprocess.run(["bash", str(repo / f".gpu-{n}" / "join.sh")], capture_output=True, text=True, env=env)


def _stage(repo, n, stage):
  """What calls 1 to n-1 leave on the GPU machine."""
  stage.mkdir(exist_ok=True)
  for i in range(1, n):
    shutil.copy(repo / f".gpu-{i}" / "part", stage / f"part.{i}")


@pytest.mark.parametrize("n", [2, 3, 4])
def test_parts_join_back_to_the_archive(tmp_path, n):
  repo, payload = _checkout(tmp_path)
  r = _split(repo, str(n))
  assert r.returncode == 0, r.stderr
  sizes = [(repo / f".gpu-{i}" / "part").stat().st_size for i in range(1, n + 1)]
  assert max(sizes) - min(sizes) <= n and not (repo / f".gpu-{n + 1}").exists()
  assert f'{n}. carry [".gpu-{n}"]' in r.stdout
  stage, dest = tmp_path / "stage", tmp_path / "dest"
  dest.mkdir()
  _stage(repo, n, stage)
  j = _join(repo, n, stage, dest)
  assert j.returncode == 0, j.stderr
  assert (dest / "site" / "warp" / "kernel.txt").read_bytes() == payload
  assert list(stage.iterdir()) == []  # the staged parts and the joined archive are cleaned up
  again = _join(repo, n, stage, dest)  # already unpacked: nothing to do, though the parts are gone
  assert again.returncode == 0 and again.stdout == f"gpu_split: {dest}/site already unpacked\n"


def test_a_fresh_machine_or_a_damaged_part_is_refused(tmp_path):
  repo, _ = _checkout(tmp_path)
  assert _split(repo).returncode == 0
  stage, dest = tmp_path / "stage", tmp_path / "dest"
  dest.mkdir()
  stage.mkdir()
  j = _join(repo, 3, stage, dest)  # calls 1 and 2 did not reach this machine
  assert j.returncode == 3 and "part.1 is missing" in j.stderr and not (dest / "site").exists()
  _stage(repo, 3, stage)
  damaged = bytearray((stage / "part.2").read_bytes())
  damaged[100] ^= 0xFF
  (stage / "part.2").write_bytes(bytes(damaged))
  j = _join(repo, 3, stage, dest)
  assert j.returncode == 4 and "checksum mismatch" in j.stderr and not (dest / "site").exists()


@pytest.mark.parametrize("n", ["1", "x", "0"])
def test_bad_part_count_is_refused(tmp_path, n):
  repo, _ = _checkout(tmp_path)
  r = _split(repo, n)
  assert r.returncode == 2 and r.stderr.strip() == f"gpu_split: N must be a whole number of at least 2, not '{n}'"
  assert not any(p.name.startswith(".gpu-") and p.name[5:].isdigit() for p in repo.iterdir())


def test_without_gpu_stage_it_says_what_to_run(tmp_path):
  repo = tmp_path / "repo"
  repo.mkdir()
  subprocess.run(["git", "init", "-q", str(repo)], check=True)
  r = _split(repo)
  assert r.returncode == 2 and "run ../shared/tools/gpu-stage first" in r.stderr
