#!/usr/bin/env bash
# Checks the links of the documentation (README.md and docs/*.md): every relative link must name
# a file or folder that exists, and every #anchor a heading of the Markdown file it points to
# (GitHub's slugs: lower case, punctuation dropped, spaces turned into hyphens, -1, -2, ... for
# repeated headings). Web links (scheme:...) are not followed. Links inside fenced code blocks
# and code spans are not links. Prints each broken link as FILE:LINE: TARGET: why, and exits 1
# when there is one. Usage: scripts/check-doc-links.sh [ROOT]   (default: the repository)
set -euo pipefail
root="${1:-$(dirname "$0")/..}"
cd "$root"
export LC_ALL=C.UTF-8

files=(README.md docs/*.md)
declare -A anchors    # "file#slug" -> 1
declare -A scanned    # file -> 1 once its headings are in anchors

# The text of a file with fenced code blocks blanked (line numbers kept) and code spans removed.
prose() {
  awk '
    /^[ \t]*(```|~~~)/ { fence = !fence; print ""; next }
    fence { print ""; next }
    { gsub(/`[^`]*`/, ""); print }
  ' "$1"
}

# GitHub's anchor of a heading's text.
slug() {
  local text="$1"
  # Links keep their text, images and emphasis marks go (as in the rendered heading).
  text=$(sed -E 's/!\[[^]]*\]\([^)]*\)//g; s/\[([^]]*)\]\([^)]*\)/\1/g' <<<"$text")
  text="${text,,}"
  text=$(sed -E 's/[^[:alnum:] _-]//g; s/ /-/g' <<<"$text")
  printf '%s' "$text"
}

scan_headings() {
  local file="$1" line text base s n
  [[ -n "${scanned[$file]:-}" ]] && return 0
  scanned[$file]=1
  declare -A seen=()
  while IFS= read -r line; do
    [[ "$line" =~ ^\ {0,3}#{1,6}[[:space:]]+(.*)$ ]] || continue
    text="${BASH_REMATCH[1]}"
    # Closing hashes and the spaces round the text are not part of it.
    text=$(sed -E 's/[[:space:]]+#+[[:space:]]*$//; s/[[:space:]]+$//' <<<"$text")
    base=$(slug "$text")
    s="$base"
    if [[ -n "${seen[$base]:-}" ]]; then
      n=${seen[$base]}
      s="$base-$n"
      seen[$base]=$((n + 1))
    else
      seen[$base]=1
    fi
    anchors["$file#$s"]=1
  done < <(awk '/^[ \t]*(```|~~~)/ { fence = !fence; next } !fence' "$file")
}

# Every link target of a file, as "LINE<tab>TARGET": inline links and images, reference
# definitions, and src/href attributes.
targets() {
  prose "$1" | awk '
    {
      line = $0
      while (match(line, /\]\([^)]*\)/)) {
        t = substr(line, RSTART + 2, RLENGTH - 3)
        sub(/^[ \t<]+/, "", t); sub(/[ \t]+("[^"]*"|'"'"'[^'"'"']*'"'"')?[ \t]*$/, "", t); sub(/>$/, "", t)
        print NR "\t" t
        line = substr(line, RSTART + RLENGTH)
      }
      if (match($0, /^ ? ? ?\[[^]]+\]:[ \t]+[^ \t]+/)) {
        t = $0; sub(/^ ? ? ?\[[^]]+\]:[ \t]+/, "", t); sub(/[ \t].*$/, "", t)
        print NR "\t" t
      }
      line = $0
      while (match(line, /(src|href)="[^"]*"/)) {
        t = substr(line, RSTART, RLENGTH); sub(/^(src|href)="/, "", t); sub(/"$/, "", t)
        print NR "\t" t
        line = substr(line, RSTART + RLENGTH)
      }
    }
  '
}

broken=0
checked=0
for file in "${files[@]}"; do
  [[ -f "$file" ]] || continue
  dir=$(dirname "$file")
  while IFS=$'\t' read -r lineno target; do
    [[ -z "$target" ]] && continue
    # Web and mail links: not followed.
    [[ "$target" =~ ^[A-Za-z][A-Za-z0-9+.-]*: ]] && continue
    checked=$((checked + 1))
    path="${target%%#*}"
    anchor=""
    [[ "$target" == *"#"* ]] && anchor="${target#*#}"
    if [[ -z "$path" ]]; then
      resolved="$file"
    elif [[ "$path" == /* ]]; then
      resolved=".${path}"
    else
      resolved="$dir/$path"
    fi
    # Percent-encoded spaces, as GitHub writes them.
    resolved="${resolved//%20/ }"
    if [[ ! -e "$resolved" ]]; then
      echo "$file:$lineno: $target: no such file ($resolved)"
      broken=$((broken + 1))
      continue
    fi
    if [[ -n "$anchor" && "$resolved" == *.md ]]; then
      resolved=$(realpath --relative-to=. "$resolved")
      scan_headings "$resolved"
      if [[ -z "${anchors["$resolved#${anchor,,}"]:-}" ]]; then
        echo "$file:$lineno: $target: no heading with the anchor #$anchor in $resolved"
        broken=$((broken + 1))
      fi
    fi
  done < <(targets "$file")
done

if ((broken > 0)); then
  echo "check-doc-links: $broken broken link(s) of $checked checked" >&2
  exit 1
fi
echo "check-doc-links: $checked links in ${#files[@]} files, none broken"
