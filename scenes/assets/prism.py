# Writes scenes/assets/prism.obj and prints the geometry of scenes/spectral-prism.toml: the
# minimum-deviation beam of SF11 at 550 nm, the exit directions at 450/550/650 nm, the wall and
# camera placement. Usage: python3 scenes/assets/prism.py scenes/assets/prism.obj
import math
def sf11(l):
    l=l/1000.0; l2=l*l
    B=(1.73759695,0.313747346,1.89878101); C=(0.013188707,0.0623068142,155.23629)
    return math.sqrt(1+sum(b*l2/(l2-c) for b,c in zip(B,C)))
A=math.radians(60); n=sf11(550)
D=2*math.asin(n*math.sin(A/2))-A; th1=(D+A)/2
print("n550",n,"Dmin deg",math.degrees(D),"theta1",math.degrees(th1))
r=1/math.sqrt(3)
V=[(r*math.cos(math.radians(a)), r*math.sin(math.radians(a))) for a in (0,120,240)]  # (x,z)
# face 1: V0->V1, outward normal = rotate edge by -90 pointing away from centroid
def norm(a,b):
    ex,ez=b[0]-a[0],b[1]-a[1]; nx,nz=ez,-ex; L=math.hypot(nx,nz); nx,nz=nx/L,nz/L
    mx,mz=(a[0]+b[0])/2,(a[1]+b[1])/2
    if nx*mx+nz*mz<0: nx,nz=-nx,-nz
    return (nx,nz),(mx,mz)
n1,m1=norm(V[0],V[1]); n2,m2=norm(V[0],V[2])
print("face1 normal",n1,"mid",m1,"face2 normal",n2,"mid",m2)
# incoming direction: makes angle th1 with -n1, rotated towards the apex side... inside ray should be parallel to base (along the direction V1->V2? base is V1V2 vertical x=-r/2), i.e. internal along +-z.
def rot(v,a): c,s=math.cos(a),math.sin(a); return (c*v[0]-s*v[1], s*v[0]+c*v[1])
def refract(d,nrm,eta):  # nrm against d
    c=-(d[0]*nrm[0]+d[1]*nrm[1]); k=1-eta*eta*(1-c*c)
    if k<0: return None
    return (eta*d[0]+(eta*c-math.sqrt(k))*nrm[0], eta*d[1]+(eta*c-math.sqrt(k))*nrm[1])
best=None
for sgn in (1,-1):
    d=rot((-n1[0],-n1[1]),sgn*th1)
    t=refract(d,n1,1/n)
    if abs(t[0])<1e-6 or True:
        print("sgn",sgn,"inside",t)
        if abs(t[0])<1e-3: best=d
d_in=best; print("d_in",d_in)
def exitdir(l):
    nn=sf11(l); t=refract(d_in,n1,1/nn)
    # travel to face 2 then refract out with eta=nn, normal -> outward n2 (d·n2>0), use -n2 against
    return refract(t,(-n2[0],-n2[1]),nn)
for l in (450,550,650):
    e=exitdir(l); print(l, e, math.degrees(math.acos(e[0]*d_in[0]+e[1]*d_in[1])))

import sys
H=0.8
def v3(p,y): return (p[0],y,p[1])
verts=[v3(p,0.0) for p in V]+[v3(p,H) for p in V]
cen=(0.0,H/2,0.0)
def sub(a,b): return tuple(x-y for x,y in zip(a,b))
def cross(a,b): return (a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0])
def dot(a,b): return sum(x*y for x,y in zip(a,b))
tris=[(0,1,2),(3,4,5)]
for i in range(3):
    j=(i+1)%3
    tris+= [(i,j,j+3),(i,j+3,i+3)]
out=[]
for t in tris:
    a,b,c=[verts[k] for k in t]
    nrm=cross(sub(b,a),sub(c,a)); m=tuple((a[k]+b[k]+c[k])/3 for k in range(3))
    if dot(nrm,sub(m,cen))<0: t=(t[0],t[2],t[1])
    out.append(t)
with open(sys.argv[1],'w') as f:
    f.write("# A 60-degree prism of side 1 and height 0.8 standing on y = 0, apex towards +x (scenes/spectral-prism.toml).\n")
    for v in verts: f.write("v %.6f %.6f %.6f\n"%v)
    for t in out: f.write("f %d %d %d\n"%tuple(k+1 for k in t))
e=exitdir(550); y=0.4
m1_3=(m1[0],y,m1[1]); m2_3=(m2[0],y,m2[1])
light=(m1[0]-d_in[0]*3, y, m1[1]-d_in[1]*3)
wall=(m2[0]+e[0]*2.5, y, m2[1]+e[1]*2.5)
perp=(-e[1],e[0])
mid=((m2[0]+wall[0])/2,(m2[1]+wall[2])/2)
cam=(mid[0]+perp[0]*3.2, 1.6, mid[1]+perp[1]*3.2)
ang=math.degrees(math.atan2(-e[0], -e[1]))
print("light",light,"wall",wall,"cam",cam,"target",(mid[0],0.35,mid[1]),"wall normal",(-e[0],0,-e[1]),"yaw",ang)
