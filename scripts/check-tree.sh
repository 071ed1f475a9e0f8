#!/usr/bin/env bash
# Tree hygiene: fails (exit 1, naming each file) when a tracked file is an
# executable binary (ELF, Mach-O or PE magic, or one that file(1) calls an
# executable, shared object or relocatable object) or is larger than 1 MB
# outside the places documented for large files: docs/images/ (pictures),
# docs/performance/ (benchmark data and plots) and tests/fuzz/corpus/ (fuzz
# seeds). Build outputs belong in build/, which .gitignore ignores.
set -euo pipefail
cd "$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel)"

# One pass over the tracked files: magic numbers and sizes.
problems=$(git ls-files -z | perl -0 -ne '
  chomp;
  my $path = $_;
  next if -l $path || ! -f $path;       # links hold no content; deleted files are not checked
  my $size = -s $path;
  open(my $fh, "<:raw", $path) or die "check-tree: cannot read $path: $!\n";
  my $n = read($fh, my $head, 64);
  close $fh;
  my $kind = "";
  if ($n >= 4) {
    my $m = unpack("H8", $head);
    if ($m eq "7f454c46") { $kind = "ELF binary" }
    elsif ($m =~ /^(feedface|feedfacf|cefaedfe|cffaedfe)$/) { $kind = "Mach-O binary" }
    elsif ($m eq "cafebabe") { $kind = "Mach-O universal binary" }
    elsif (substr($head, 0, 2) eq "MZ" && $n >= 64) {
      # A PE file: "MZ", then at offset 0x3c the offset of the "PE\0\0" signature.
      my $pe = unpack("V", substr($head, 0x3c, 4));
      if (open(my $f2, "<:raw", $path)) {
        seek($f2, $pe, 0); read($f2, my $sig, 4); close $f2;
        $kind = "PE (Windows) executable" if defined $sig && $sig eq "PE\0\0";
      }
    }
  }
  print "$path is a binary ($kind); build outputs must not be committed\n" if $kind ne "";
  if ($size > 1024 * 1024 && $path !~ m{^(docs/images/|docs/performance/|tests/fuzz/corpus/)}) {
    print "$path is $size bytes (> 1 MB) outside docs/images/, docs/performance/, tests/fuzz/corpus/\n";
  }
')

# file(1), where installed, for executables the magic numbers above miss.
if command -v file >/dev/null 2>&1; then
  more=$(git ls-files -z | xargs -0 -r file -N -0 -- 2>/dev/null | perl -ne '
    my ($path, $what) = split /\0/, $_, 2;
    next unless defined $what;
    $what =~ s/^[:\s]+|\s+$//g;
    next if $what =~ /script|text/;     # scripts are "executable" to file(1) too
    next if $what =~ /^(ELF|Mach-O|PE32)/;   # already reported by magic number
    print "$path is a binary ($what); build outputs must not be committed\n"
      if $what =~ /executable|shared object|relocatable/;
  ')
  if [ -n "$more" ]; then
    problems="${problems:+$problems$'\n'}$more"
  fi
fi

if [ -n "$problems" ]; then
  while IFS= read -r line; do echo "check-tree: $line" >&2; done <<< "$problems"
  exit 1
fi
echo "check-tree: $(git ls-files | wc -l) tracked files: no binaries, none over 1 MB outside the documented places"
