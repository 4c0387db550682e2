# A program's --help put in the conventions help2man reads (deb_docs.cmake): the usage lines as
# "Usage:" and "or:" lines (the SYNOPSIS), a usage line's continuation joined to it; a blank line
# after the usage starts "*Commands*" (a section), whose paragraphs become tagged ones: indented
# by two, and "WORDS: text" given the two spaces after the colon that make WORDS the tag, its
# continuation lines put under the text. Help with no blank line after its usage is left as it
# is (the DESCRIPTION).
function flush() { if (usage != "") print usage; usage = "" }
NR == 1 { sub(/^usage:/, "Usage:"); usage = $0; state = "usage"; next }
state == "usage" && /^ +\[/ { sub(/^ +/, " "); usage = usage $0; next }
state == "usage" && /^ +[^ ]/ { flush(); sub(/^ +/, ""); usage = "   or: " $0; next }
state == "usage" && /^$/ { flush(); print ""; print "*Commands*"; print ""; state = "body"; next }
state == "usage" { flush(); state = "text" }
state == "body" && /^$/ { indent = ""; print; next }
state == "body" && indent == "" && /^[^ ][^:]*: / && !/^[^ ]+  / {
	tag = substr($0, 1, index($0, ": "))
	print "  " tag "  " substr($0, length(tag) + 2)
	indent = sprintf("%*s", length(tag) + 4, "")
	next
}
state == "body" && indent != "" { sub(/^ +/, ""); print indent $0; next }
state == "body" { print "  " $0; next }
{ print }
END { flush() }
