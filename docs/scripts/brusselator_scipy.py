"""Cross-check of the `brusselator` zoo reference (crates/ode/src/zoo/brusselator_500.txt): SciPy's Radau on the
1-D Brusselator, N = 500, alpha = 1/50, t in [0, 10], with the analytic sparse Jacobian. Not part of CI.

    python3 -m venv /tmp/scipyvenv && /tmp/scipyvenv/bin/pip install scipy
    /tmp/scipyvenv/bin/python docs/scripts/brusselator_scipy.py 1e-12 /tmp/scipy12.txt

Measured 2026-12-15 (SciPy 1.17.1, rtol = atol = 1e-12, 16 s): max |difference| to the stored reference
1.3e-11 (the stored one: sparse RODAS4 at rtol = atol = 1e-12; the same at 1e-11 differs by 1.5e-11).
"""
import numpy as np, scipy, sys, time
from scipy.integrate import solve_ivp
from scipy.sparse import lil_matrix, csc_matrix
N=500; a=0.02; c=a*(N+1)**2
x=np.arange(1,N+1)/(N+1)
y0=np.empty(2*N); y0[0::2]=1+np.sin(2*np.pi*x); y0[1::2]=3.0
def f(t,y):
    u=y[0::2]; v=y[1::2]
    ul=np.concatenate(([1.0],u[:-1])); ur=np.concatenate((u[1:],[1.0]))
    vl=np.concatenate(([3.0],v[:-1])); vr=np.concatenate((v[1:],[3.0]))
    d=np.empty_like(y)
    d[0::2]=1+u*u*v-4*u+c*(ul-2*u+ur)
    d[1::2]=3*u-u*u*v+c*(vl-2*v+vr)
    return d
def jac(t,y):
    J=lil_matrix((2*N,2*N))
    for i in range(N):
        iu,iv=2*i,2*i+1; u,v=y[iu],y[iv]
        J[iu,iu]=2*u*v-4-2*c; J[iu,iv]=u*u; J[iv,iu]=3-2*u*v; J[iv,iv]=-u*u-2*c
        if i>0: J[iu,iu-2]=c; J[iv,iv-2]=c
        if i<N-1: J[iu,iu+2]=c; J[iv,iv+2]=c
    return csc_matrix(J)
tol=float(sys.argv[1])
t0=time.time()
s=solve_ivp(f,(0,10),y0,method='Radau',rtol=tol,atol=tol,jac=jac)
print(scipy.__version__, s.status, s.nfev, s.njev, s.nlu, time.time()-t0, file=sys.stderr)
np.savetxt(sys.argv[2], s.y[:,-1])
