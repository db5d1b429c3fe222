# For conda and Binder. Python is pinned; everything else comes from the same pinned, hashed lock
# that `make install` uses, so the stored notebook outputs hold here too (defusedxml, which reads
# the untrusted URDF files, among them). pip checks every hash; the course's own package has no
# file to hash, so it is installed in a second step, without dependencies (Binder runs postBuild):
#   conda env create -f environment.yml && conda activate course-kin
#   python -m pip install --no-deps -e . && jupyter lab
name: course-kin
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.lock
