# Instruction profile of a firmware run: see profile.sh.
import sys, subprocess, collections, re
elf, tb = sys.argv[1], sys.argv[2]
dis = subprocess.run(["llvm-objdump","-d","--no-show-raw-insn",elf],capture_output=True,text=True).stdout
addrs=[]
for line in dis.splitlines():
    m=re.match(r"\s+([0-9a-f]+):\s+\S",line)
    if m: addrs.append(int(m.group(1),16))
addrs=sorted(set(addrs)); idx={a:i for i,a in enumerate(addrs)}
cnt=collections.Counter()
for line in open(tb):
    pc,n,c=line.split(); pc=int(pc,16)&~1; n=int(n); c=int(c)
    if c==0 or pc not in idx: continue
    i=idx[pc]
    for a in addrs[i:i+n]: cnt[a]+=c
total=sum(cnt.values())
pcs=sorted(cnt)
inp="\n".join(hex(a) for a in pcs)
out=subprocess.run(["llvm-symbolizer","--inlining","--functions=linkage","--demangle","-e",elf],input=inp,capture_output=True,text=True).stdout
blocks=out.strip("\n").split("\n\n")
inner=collections.Counter(); stage=collections.Counter()
for a,b in zip(pcs,blocks):
    lines=b.split("\n"); funcs=[lines[i] for i in range(0,len(lines),2)]
    files=[lines[i+1] for i in range(0,len(lines)-1,2)]
    def short(f): 
        f=re.sub(r"::h[0-9a-f]{16}$","",f); return f
    inner[short(funcs[0])+"  @"+files[0].split("/")[-1].split(":")[0]]+=cnt[a]
    # stage: first core frame from the outside that is inside planner::cfm plan
    chain=[short(f) for f in funcs]
    s=None
    for k in range(len(chain)-1,-1,-1):
        if "plan_inner" in chain[k] or "CfmPlanner" in chain[k] and "plan" in chain[k]:
            s=chain[k-1] if k>0 else chain[k]
    stage[s or chain[-1]]+=cnt[a]
print("total", total)
print("--- innermost function")
for k,v in inner.most_common(30): print(f"{v/total*100:6.2f}%  {v:>11}  {k}")
print("--- frame called from the planner's plan")
for k,v in stage.most_common(25): print(f"{v/total*100:6.2f}%  {v:>11}  {k}")
