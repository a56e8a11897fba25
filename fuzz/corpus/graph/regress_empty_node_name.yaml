graph: broken
nodes:
  - name: !
    type: te”””””””””ÿÿ`@Óz@””””””””””””””””””””””””out}
  - name: !
    type: test/NmberÕ
    params: {cuont: 3}
