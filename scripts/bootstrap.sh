#!/usr/bin/env bash
# Sets up what clothsoc needs to build: the Debian packages of the toolchain and
# libraries, then SystemC 3.0.1 compiled from Debian's source package into a
# project-local prefix (.deps/, git-ignored). Idempotent: a second run installs
# nothing and compiles nothing.
#
# Every failure names its cause and the fix, and leaves nothing half-installed:
# work happens in temporary folders that are renamed into place only when done.
set -Eeuo pipefail

readonly SYSTEMC_VERSION=3.0.1
readonly SYSTEMC_DEB_VERSION=3.0.1-1
readonly SYSTEMC_TARBALL_NAME="systemc_${SYSTEMC_VERSION}.orig.tar.xz"
readonly SYSTEMC_SHA256=10804a3635ca8130e6a816b99f223811b5921ec7da8040f35900bdb539ef6605
# Must match CMAKE_CXX_STANDARD in the top-level CMakeLists.txt: SystemC's API
# check symbol (sc_api_version_*_cxx<std>) encodes it, so a mismatch fails at link time.
readonly CXX_STANDARD=20
readonly SYSTEMC_BUILD_TYPE=Release

# Debian packages the build, the tests and the benchmarks need (gtkwave: its
# vcd2fst converts traces in the tests; and users open the traces with it;
# xvfb: the test gtkwave_view opens the save files in GTKWave on a virtual
# display; x11-apps: xwd, with which scripts/gtkwave_screenshots.sh grabs it).
readonly PACKAGES=(cmake ninja-build gcc g++ make libeigen3-dev libgtest-dev libgmock-dev
  libbenchmark-dev nlohmann-json3-dev libcli11-dev xz-utils python3-matplotlib gtkwave xvfb x11-apps)

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deps_dir=${CLOTHSOC_DEPS_DIR:-$root/.deps}
suite=${CLOTHSOC_SYSTEMC_SUITE:-trixie}
tarball=${CLOTHSOC_SYSTEMC_TARBALL:-}
use_apt=1
[[ ${CLOTHSOC_NO_APT:-0} == 1 ]] && use_apt=0
quiet=0

usage() {
  cat <<EOF
Usage: scripts/bootstrap.sh [--systemc-tarball PATH] [--no-apt] [--quiet] [--help]

Installs the missing Debian packages (${PACKAGES[*]}),
then builds SystemC ${SYSTEMC_VERSION} from source into \$CLOTHSOC_DEPS_DIR (default .deps/).

  --systemc-tarball PATH  use this ${SYSTEMC_TARBALL_NAME} instead of downloading it
                          (its SHA-256 is still checked); also CLOTHSOC_SYSTEMC_TARBALL
  --no-apt                install no package; a missing one is an error (CLOTHSOC_NO_APT=1)
  --quiet                 print only errors

Environment:
  SYSTEMC_HOME            an existing SystemC 3.0 install to use instead of building one
  CMAKE_PREFIX_PATH       searched for an existing SystemC 3.0 install too
  CXX, CC                 the compilers (default c++ and cc); SystemC is built with them
  CLOTHSOC_APT_MIRROR     the Debian mirror URI (default: read from this machine's apt sources)
  CLOTHSOC_SYSTEMC_SUITE  the Debian suite carrying systemc ${SYSTEMC_DEB_VERSION} (default trixie)
EOF
}

say() { ((quiet)) || printf 'bootstrap: %s\n' "$*"; }
die() {
  printf 'bootstrap: error: %s\n' "$1" >&2
  shift
  local line
  for line in "$@"; do printf 'bootstrap:   %s\n' "$line" >&2; done
  exit 1
}

while (($#)); do
  case $1 in
  --systemc-tarball)
    (($# >= 2)) || die "--systemc-tarball needs a path"
    tarball=$2
    shift 2
    ;;
  --systemc-tarball=*)
    tarball=${1#*=}
    shift
    ;;
  --no-apt)
    use_apt=0
    shift
    ;;
  --quiet | -q)
    quiet=1
    shift
    ;;
  --help | -h)
    usage
    exit 0
    ;;
  *)
    usage >&2
    die "unknown option '$1'"
    ;;
  esac
done

# Temporary files and folders, removed on any exit so a failure leaves no half state.
cleanup_paths=()
cleanup() {
  local p
  for p in "${cleanup_paths[@]}"; do rm -rf -- "$p"; done
}
trap cleanup EXIT

as_root() {
  if ((EUID == 0)); then
    "$@"
  elif command -v sudo >/dev/null 2>&1; then
    sudo "$@"
  else
    die "installing packages needs root, and sudo is not installed" \
      "fix: run as root, or install these packages yourself and rerun with --no-apt: $*"
  fi
}

# ---------------------------------------------------------------- packages
install_packages() {
  if ! command -v dpkg-query >/dev/null 2>&1; then
    say "no dpkg on this machine: not installing packages; checking the tools instead"
    return
  fi
  local missing=() p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then
    say "packages: all ${#PACKAGES[@]} present"
    return
  fi
  if ((!use_apt)); then
    die "missing Debian packages: ${missing[*]}" \
      "fix: install them (apt-get install ${missing[*]}), or run without --no-apt"
  fi
  command -v apt-get >/dev/null 2>&1 ||
    die "missing Debian packages (${missing[*]}) and apt-get is not available" \
      "fix: install them with this system's package manager and rerun with --no-apt"
  say "packages: installing ${missing[*]}"
  as_root apt-get update -qq ||
    die "apt-get update failed (no network, or a broken apt source?)" \
      "fix: check /etc/apt/sources.list* and the network, or install the packages by hand: ${missing[*]}"
  local log
  log=$(mktemp)
  cleanup_paths+=("$log")
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >"$log" 2>&1 || {
    cat "$log" >&2
    die "apt-get install failed for: ${missing[*]}" \
      "fix: read apt's message above; on a distribution without these names install the equivalents and use --no-apt"
  }
}

# ---------------------------------------------------------------- tools
cxx=""
cc=""
compiler_key=""
check_tools() {
  local t
  for t in cmake ninja tar xz sha256sum; do
    command -v "$t" >/dev/null 2>&1 ||
      die "required tool '$t' not found on PATH" "fix: install it (see the package list in scripts/bootstrap.sh --help)"
  done
  cxx=$(command -v "${CXX:-c++}" 2>/dev/null) ||
    die "no C++ compiler: '${CXX:-c++}' not found" "fix: apt-get install g++, or set CXX to a C++20 compiler"
  cc=$(command -v "${CC:-cc}" 2>/dev/null) ||
    die "no C compiler: '${CC:-cc}' not found (SystemC's build needs one)" "fix: apt-get install gcc, or set CC"
  # The compiler identity as CMake reports it (CMAKE_CXX_COMPILER_ID-VERSION), so
  # that the top-level CMakeLists.txt finds the SystemC built with this compiler.
  local macros
  macros=$(echo | "$cxx" -dM -E -x c++ - 2>/dev/null) ||
    die "the C++ compiler '$cxx' does not run" "fix: check the installation of $cxx, or set CXX"
  macro() { sed -n "s/^#define $1 \(.*\)$/\1/p" <<<"$macros"; }
  if grep -q '__clang__' <<<"$macros"; then
    compiler_key="Clang-$(macro __clang_major__).$(macro __clang_minor__).$(macro __clang_patchlevel__)"
  elif grep -q '__GNUC__' <<<"$macros"; then
    compiler_key="GNU-$(macro __GNUC__).$(macro __GNUC_MINOR__).$(macro __GNUC_PATCHLEVEL__)"
  else
    die "unsupported C++ compiler '$cxx' (neither GCC nor Clang)" "fix: set CXX to g++ or clang++"
  fi
  local cmake_version
  cmake_version=$(cmake --version | sed -n '1s/[^0-9]*\([0-9][0-9.]*\).*/\1/p')
  printf '%s\n3.22\n' "$cmake_version" | sort -V -C -r ||
    die "cmake $cmake_version is too old (3.22 or newer needed)" "fix: install a newer cmake"
  say "tools: $cxx ($compiler_key), cmake $cmake_version"
}

# ---------------------------------------------------------------- existing SystemC
# Prints the config dir of a SystemC install under prefix $1 if there is one.
systemc_config_dir() {
  local d
  for d in "$1"/lib*/cmake/SystemCLanguage "$1"/share/cmake/SystemCLanguage; do
    [[ -f $d/SystemCLanguageConfig.cmake ]] && {
      echo "$d"
      return 0
    }
  done
  return 1
}

# Checks that the SystemC under config dir $1 (found through $2) is 3.0.x built for our standard.
check_existing_systemc() {
  local dir=$1 via=$2 version std
  version=$(sed -n 's/^set *( *PACKAGE_VERSION *"\([^"]*\)".*/\1/p' "$dir/SystemCLanguageConfigVersion.cmake" 2>/dev/null || true)
  [[ $version == 3.0.* ]] ||
    die "the SystemC found through $via is version '${version:-unknown}', not 3.0.x ($dir)" \
      "fix: point $via at a SystemC 3.0 install, or unset it to let this script build SystemC $SYSTEMC_VERSION"
  std=$(sed -n 's/^set *( *SystemC_CXX_STANDARD *\([0-9]*\) *).*/\1/p' "$dir/SystemCLanguageConfig.cmake")
  [[ $std == "$CXX_STANDARD" ]] ||
    die "the SystemC found through $via was built for C++${std:-?}, this project uses C++$CXX_STANDARD ($dir)" \
      "(SystemC's API check symbol encodes the standard: the link would fail)" \
      "fix: rebuild it with -DCMAKE_CXX_STANDARD=$CXX_STANDARD, or unset $via to let this script build one"
  say "systemc: using SystemC $version from $via ($dir)"
}

find_existing_systemc() {
  local dir p
  if [[ -n ${SYSTEMC_HOME:-} ]]; then
    dir=$(systemc_config_dir "$SYSTEMC_HOME") ||
      die "SYSTEMC_HOME=$SYSTEMC_HOME holds no SystemC CMake package (lib*/cmake/SystemCLanguage)" \
        "fix: point SYSTEMC_HOME at the install prefix of a SystemC 3.0 built with CMake, or unset it"
    check_existing_systemc "$dir" SYSTEMC_HOME
    return 0
  fi
  local IFS=:
  for p in ${CMAKE_PREFIX_PATH:-}; do
    [[ -n $p ]] || continue
    if dir=$(systemc_config_dir "$p"); then
      check_existing_systemc "$dir" CMAKE_PREFIX_PATH
      return 0
    fi
  done
  return 1
}

# ---------------------------------------------------------------- the source tarball
verify_sha256() { # file -> 0 if it has the pinned checksum
  [[ $(sha256sum "$1" | cut -d' ' -f1) == "$SYSTEMC_SHA256" ]]
}

# Reads the first Debian archive URI and its keyring from this machine's apt sources.
mirror_uri=""
mirror_keyring=""
detect_mirror() {
  if [[ -n ${CLOTHSOC_APT_MIRROR:-} ]]; then
    mirror_uri=$CLOTHSOC_APT_MIRROR
  else
    local f line
    # deb822 sources: the first stanza of type deb whose URI is not a security or updates archive.
    for f in /etc/apt/sources.list.d/*.sources; do
      [[ -f $f ]] || continue
      line=$(awk '
        function flush() { if (isdeb && uri != "" && uri !~ /security/ && suites !~ /security/) { print uri "|" key; found = 1; exit } }
        /^[[:space:]]*$/ { flush(); isdeb = 0; uri = ""; key = ""; suites = ""; next }
        tolower($1) == "types:" { isdeb = ($0 ~ /[[:space:]]deb([[:space:]]|$)/) }
        tolower($1) == "uris:" { uri = $2 }
        tolower($1) == "suites:" { suites = $0 }
        tolower($1) == "signed-by:" { key = $2 }
        END { if (!found) flush() }' "$f")
      if [[ -n $line ]]; then
        mirror_uri=${line%%|*}
        mirror_keyring=${line#*|}
        break
      fi
    done
    # One-line sources: "deb [options] URI suite components".
    if [[ -z $mirror_uri && -f /etc/apt/sources.list ]]; then
      mirror_uri=$(awk '$1 == "deb" { i = 2; if ($2 ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
                         if ($i !~ /security/) { print $i; exit } }' /etc/apt/sources.list)
    fi
  fi
  [[ -n $mirror_uri ]] ||
    die "found no Debian archive in this machine's apt sources (/etc/apt/sources.list*)" \
      "fix: set CLOTHSOC_APT_MIRROR to a Debian mirror URI, or pass --systemc-tarball PATH, or set SYSTEMC_HOME"
  if [[ -z $mirror_keyring || ! -f $mirror_keyring ]]; then
    mirror_keyring=/usr/share/keyrings/debian-archive-keyring.gpg
  fi
}

# Downloads the upstream tarball of Debian's systemc source package to $1.
download_tarball() {
  local dest=$1
  command -v apt-get >/dev/null 2>&1 && [[ -x /usr/lib/apt/apt-helper ]] ||
    die "cannot download SystemC: apt is not available on this machine" \
      "fix: pass --systemc-tarball PATH (a ${SYSTEMC_TARBALL_NAME}), or set SYSTEMC_HOME to a SystemC 3.0 install"
  detect_mirror
  # A private apt configuration: the deb-src entry, its lists and caches live under
  # .deps/apt, so the machine's own apt state is neither read for sources nor changed.
  local apt_dir=$deps_dir/apt
  mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$apt_dir/parts"
  printf 'deb-src [signed-by=%s] %s %s main\n' "$mirror_keyring" "$mirror_uri" "$suite" >"$apt_dir/sources.list"
  local apt_opts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=$apt_dir/parts"
    -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache"
    -o Acquire::Retries=1 -o Acquire::http::Timeout=30 -o Acquire::https::Timeout=30 -o Acquire::Languages=none)
  ((EUID == 0)) && apt_opts+=(-o APT::Sandbox::User=root)
  say "systemc: reading the '$suite' source index from $mirror_uri"
  local log=$apt_dir/last.log
  # --error-on=any: a source that cannot be fetched is an error, not a warning.
  if ! apt-get "${apt_opts[@]}" --error-on=any update >"$log" 2>&1 ||
    ! compgen -G "$apt_dir/lists/*Sources*" >/dev/null; then
    cat "$log" >&2
    die "cannot read the Debian source index for suite '$suite' at $mirror_uri (no network, or no such suite there)" \
      "fix: check the network, set CLOTHSOC_APT_MIRROR or CLOTHSOC_SYSTEMC_SUITE," \
      "or pass --systemc-tarball PATH, or set SYSTEMC_HOME to a SystemC 3.0 install"
  fi
  local uris
  if ! uris=$(apt-get "${apt_opts[@]}" source --print-uris "systemc=$SYSTEMC_DEB_VERSION" 2>"$log"); then
    cat "$log" >&2
    die "the '$suite' source index at $mirror_uri has no systemc $SYSTEMC_DEB_VERSION" \
      "fix: set CLOTHSOC_SYSTEMC_SUITE to a suite that carries it, or pass --systemc-tarball PATH"
  fi
  local entry uri listed_sha
  entry=$(grep -F "/$SYSTEMC_TARBALL_NAME'" <<<"$uris" || true)
  [[ -n $entry ]] || die "apt lists no $SYSTEMC_TARBALL_NAME for systemc $SYSTEMC_DEB_VERSION" "apt printed: $uris"
  uri=$(sed -n "s/^'\([^']*\)'.*/\1/p" <<<"$entry")
  listed_sha=$(sed -n 's/.*SHA256:\([0-9a-f]*\).*/\1/p' <<<"$entry")
  [[ $listed_sha == "$SYSTEMC_SHA256" ]] ||
    die "checksum mismatch: the mirror lists SHA-256 $listed_sha for $SYSTEMC_TARBALL_NAME, expected $SYSTEMC_SHA256" \
      "refusing to build an unverified SystemC; fix: use a trustworthy mirror (CLOTHSOC_APT_MIRROR) or --systemc-tarball PATH"
  say "systemc: downloading $uri"
  if ! /usr/lib/apt/apt-helper "${apt_opts[@]}" download-file "$uri" "$dest" "SHA256:$SYSTEMC_SHA256" >"$log" 2>&1; then
    cat "$log" >&2
    rm -f -- "$dest"
    die "downloading $uri failed (see apt's message above: no network, or a checksum mismatch)" \
      "fix: check the network, or pass --systemc-tarball PATH, or set SYSTEMC_HOME"
  fi
}

# Sets $source_tarball to a verified SystemC tarball.
source_tarball=""
obtain_tarball() {
  if [[ -n $tarball ]]; then
    [[ -f $tarball ]] || die "--systemc-tarball: no such file: $tarball" "fix: give the path of $SYSTEMC_TARBALL_NAME"
    verify_sha256 "$tarball" ||
      die "checksum mismatch: $tarball has SHA-256 $(sha256sum "$tarball" | cut -d' ' -f1), expected $SYSTEMC_SHA256" \
        "refusing to build an unverified SystemC; fix: use the genuine $SYSTEMC_TARBALL_NAME of Debian's systemc $SYSTEMC_DEB_VERSION"
    source_tarball=$tarball
    say "systemc: using the verified tarball $tarball"
    return
  fi
  local cached=$deps_dir/downloads/$SYSTEMC_TARBALL_NAME
  if [[ -f $cached ]] && verify_sha256 "$cached"; then
    say "systemc: reusing the verified download $cached"
    source_tarball=$cached
    return
  fi
  mkdir -p "$deps_dir/downloads"
  local partial=$cached.partial
  cleanup_paths+=("$partial")
  download_tarball "$partial"
  verify_sha256 "$partial" ||
    die "checksum mismatch: the downloaded $SYSTEMC_TARBALL_NAME has SHA-256 $(sha256sum "$partial" | cut -d' ' -f1), expected $SYSTEMC_SHA256" \
      "refusing to build an unverified SystemC; fix: retry, use another mirror (CLOTHSOC_APT_MIRROR), or --systemc-tarball PATH"
  mv -f -- "$partial" "$cached"
  source_tarball=$cached
}

# ---------------------------------------------------------------- build SystemC
build_systemc() {
  # Keyed so that another compiler, standard or build type gets its own build,
  # and the top-level CMakeLists.txt computes the same name to find it.
  local prefix=$deps_dir/systemc-$SYSTEMC_VERSION-$compiler_key-cxx$CXX_STANDARD-$SYSTEMC_BUILD_TYPE
  if [[ -f $prefix/.complete ]]; then
    say "systemc: reusing $prefix (nothing to build)"
    return
  fi
  obtain_tarball
  mkdir -p "$deps_dir"
  local work
  work=$(mktemp -d "$deps_dir/systemc-build.XXXXXX")
  cleanup_paths+=("$work" "$prefix.partial")
  rm -rf -- "$prefix.partial"
  tar -xJf "$source_tarball" -C "$work" || die "cannot unpack $source_tarball" "fix: delete it and rerun to download it again"
  local src=$work/systemc-$SYSTEMC_VERSION
  [[ -f $src/CMakeLists.txt ]] || die "$source_tarball does not hold systemc-$SYSTEMC_VERSION/CMakeLists.txt"
  local jobs
  jobs=$(nproc 2>/dev/null || echo 2)
  say "systemc: building $SYSTEMC_VERSION ($SYSTEMC_BUILD_TYPE, C++$CXX_STANDARD, $compiler_key, $jobs jobs); about a minute on 2 cores"
  local log=$deps_dir/systemc-build.log
  if ! { cmake -S "$src" -B "$work/build" -G Ninja \
    -DCMAKE_BUILD_TYPE=$SYSTEMC_BUILD_TYPE \
    -DCMAKE_CXX_STANDARD=$CXX_STANDARD -DCMAKE_CXX_STANDARD_REQUIRED=ON \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" \
    -DENABLE_EXAMPLES=OFF -DENABLE_REGRESSION=OFF -DBUILD_SOURCE_DOCUMENTATION=OFF \
    -DDISABLE_COPYRIGHT_MESSAGE=ON \
    -DCMAKE_INSTALL_PREFIX="$prefix.partial" -DCMAKE_INSTALL_LIBDIR=lib &&
    cmake --build "$work/build" -j "$jobs" &&
    cmake --install "$work/build"; } >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    die "building SystemC $SYSTEMC_VERSION failed (the last lines of its log are above; all of it: $log)" \
      "fix: read the compiler's message; the build folder was removed, so a rerun starts clean"
  fi
  # The install went to $prefix.partial; its CMake package files use paths relative to
  # their own location, so renaming the prefix keeps them valid.
  printf 'systemc %s\ncompiler %s (%s)\nstandard c++%s\nbuild %s\nsha256 %s\n' "$SYSTEMC_VERSION" "$compiler_key" \
    "$cxx" "$CXX_STANDARD" "$SYSTEMC_BUILD_TYPE" "$SYSTEMC_SHA256" >"$prefix.partial/.complete"
  rm -rf -- "$prefix"
  mv -- "$prefix.partial" "$prefix"
  say "systemc: installed into $prefix"
}

# ---------------------------------------------------------------- main
install_packages
check_tools
if ! find_existing_systemc; then
  build_systemc
fi
say "done"
