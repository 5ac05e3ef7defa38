"""Numbers a LaTeX article's labels as LaTeX would: sections, equations (equation, align rows
without \\nonumber/\\notag, multline), theorems, lemmas, definitions, remarks (own counters)."""
import re, sys
tex = open(sys.argv[1]).read()
tex = re.sub(r'(?<!\\)%.*', '', tex)
body = tex[tex.index('\\begin{document}'):]
counters = {'equation': 0, 'theorem': 0, 'lemma': 0, 'definition': 0, 'remark': 0, 'figure': 0, 'table': 0}
sec = [0, 0]
labels = {}
current = None  # what a \label refers to
pos = 0
token = re.compile(r'\\(begin|end)\{(array|multlined|cases|matrix|pmatrix|bmatrix|split|aligned)\}|\\(section\*?|subsection\*?)\{|\\begin\{(equation|align|multline|theorem|lemma|definition|remark|figure|table)\}|\\end\{(align|equation|multline)\}|\\\\|\\label\{([^}]*)\}|\\nonumber|\\notag')
env = None
row_numbered = True
row_label = None
def close_row():
    global row_numbered, row_label
    if row_numbered:
        counters['equation'] += 1
        if row_label: labels[row_label] = ('eq', str(counters['equation']))
    row_numbered = True
    row_label = None
inner = 0
for m0 in token.finditer(body):
    if m0.group(1):
        inner += 1 if m0.group(1) == 'begin' else -1
        continue
    class M:
        def __init__(s, m): s.m = m
        def group(s, i): return s.m.group(0) if i == 0 else s.m.group(i + 2)
    m = M(m0)
    if m.group(1):
        if m.group(1).endswith('*'): current = None; continue
        if m.group(1) == 'section': sec[0] += 1; sec[1] = 0; current = ('Section', str(sec[0]))
        else: sec[1] += 1; current = ('Section', '%d.%d' % tuple(sec))
    elif m.group(2):
        e = m.group(2)
        if e in ('equation', 'align', 'multline'):
            env = e; row_numbered = True; row_label = None
        else:
            counters[e] += 1; current = (e.capitalize(), str(counters[e]))
    elif m.group(3):
        if env: close_row(); env = None
    elif m.group(0) == '\\\\':
        if env == 'align' and inner == 0: close_row()
    elif m.group(4):
        if env: row_label = m.group(4)
        elif current: labels[m.group(4)] = current
    else:  # nonumber
        if env: row_numbered = False
for k, v in labels.items(): print('%s\t%s %s' % (k, v[0], v[1]))
