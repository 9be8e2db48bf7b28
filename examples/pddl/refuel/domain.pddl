; A fuel truck serving sites: numeric fluents (fuel, demand, distances), a constant
; depot, a refuel that tops up every truck at the depot (forall + when), a delivery
; whose precondition asks for some truck with enough fuel (exists). Keywords in upper
; case on purpose: PDDL is case-insensitive.
(DEFINE (DOMAIN refuel)
  (:REQUIREMENTS :typing :equality :negative-preconditions :conditional-effects
                 :existential-preconditions :universal-preconditions :numeric-fluents
                 :action-costs)
  (:TYPES depot - site truck)
  (:CONSTANTS main - depot)
  (:PREDICATES (truck-at ?t - truck ?s - site) (road ?a ?b - site) (served ?s - site))
  (:FUNCTIONS (fuel ?t - truck) (capacity ?t - truck) (demand ?s - site)
              (dist ?a ?b - site) (total-cost))
  (:ACTION drive
    :PARAMETERS (?t - truck ?a ?b - site)
    :PRECONDITION (AND (truck-at ?t ?a) (road ?a ?b) (>= (fuel ?t) (dist ?a ?b)))
    :EFFECT (AND (NOT (truck-at ?t ?a)) (truck-at ?t ?b)
                 (decrease (fuel ?t) (dist ?a ?b))
                 (increase (total-cost) (dist ?a ?b))))
  (:ACTION deliver
    :PARAMETERS (?s - site)
    :PRECONDITION (AND (NOT (served ?s)) (NOT (= ?s main))
                       (EXISTS (?t - truck) (AND (truck-at ?t ?s) (>= (fuel ?t) (demand ?s)))))
    :EFFECT (AND (served ?s)
                 (FORALL (?t - truck) (WHEN (truck-at ?t ?s) (decrease (fuel ?t) (demand ?s))))
                 (increase (total-cost) 1)))
  (:ACTION refuel
    :PARAMETERS ()
    :PRECONDITION (EXISTS (?t - truck) (AND (truck-at ?t main) (< (fuel ?t) (capacity ?t))))
    :EFFECT (AND (FORALL (?t - truck) (WHEN (truck-at ?t main) (assign (fuel ?t) (capacity ?t))))
                 (increase (total-cost) 1))))
