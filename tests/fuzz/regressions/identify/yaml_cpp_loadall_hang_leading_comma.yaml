, 60], rpy_deg: [0, 0, -45]}
  - name: head_target
    link: head_link2
    type: pose
 f
frames# The Panda seen by two markers only (po:
  - namesitions, no o:r lientae