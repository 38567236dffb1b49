a: &a [x,x,x,x,x,x,x,x,x]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
